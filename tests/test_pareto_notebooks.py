"""The two Pareto chapters run under nbval with a reduced sweep (its parameters cell
rewritten in a copy; ``make book`` runs the defaults), dask included, their last code cell
calling the study's ``check``. (Their prose is checked with the other chapters' by
test_notebook_prose: no hand-typed measured number.)"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from dyncompare.paths import NOTEBOOKS_DIR

NAMES = ["scenarioCompareParetoRwPanels", "scenarioCompareParetoFlexPanels"]

#: reduced sweeps (a few points per scheme, enough for a three-point order fit and the checks)
REDUCED = {
    "scenarioCompareParetoRwPanels": {
        "n_workers": 1, "compare_workers": [], "timing_trials": 1, "euler_dts": [0.01, 0.005, 0.002],
        "rk2_dts": [0.02, 0.01, 0.005], "rk4_dts": [0.1, 0.05, 0.02], "rkf45_tols": [1e-4, 1e-8],
        "rkf78_tols": [1e-6, 1e-12], "adaptive_variants": True,
    },
    "scenarioCompareParetoFlexPanels": {
        "n_workers": 1, "compare_workers": [], "timing_trials": 1, "tf": 2.0, "rk2_dts": [5e-3, 1e-3, 5e-4, 2.5e-4],
        "rk4_dts": [2e-2, 2.5e-3, 2e-3, 1e-3], "rkf45_tols": [1e-4, 1e-8], "rkf78_tols": [1e-6],
        "adaptive_variants": True,
    },
}


def _reduced_copy(name: str, folder: Path, results: Path) -> Path:
    nb = json.loads((NOTEBOOKS_DIR / f"{name}.ipynb").read_text())
    cell = next(c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", []))
    lines = []
    for line in "".join(cell["source"]).splitlines():
        node = ast.parse(line).body
        target = node[0].targets[0].id if node and isinstance(node[0], ast.Assign) else None
        if target == "results_dir":
            line = f"results_dir = {str(results)!r}"
        elif target in REDUCED[name]:
            line = f"{target} = {REDUCED[name][target]!r}"
        lines.append(line)
    cell["source"] = "\n".join(lines)
    path = folder / f"{name}.ipynb"
    path.write_text(json.dumps(nb))
    return path


@pytest.mark.parametrize("name", NAMES)
def test_notebook_runs_under_nbval_with_a_reduced_sweep(name, tmp_path):
    results = tmp_path / "results"
    path = _reduced_copy(name, tmp_path, results)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).resolve().parents[1] / "src"),
                                                        os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run([sys.executable, "-m", "pytest", "--nbval-lax", "--nbval-current-env", "-q", "-p",
                           "no:cacheprovider", "--rootdir", str(tmp_path), str(path)],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-6000:] + proc.stderr[-3000:]
    data = json.loads((results / f"{name}.json").read_text())
    assert data["scenario"] == name and data["execution"]["mode"] == "local_cluster"
    assert {f"{name}_{f}.svg" for f in ("pareto", "frontier", "paretoPosition", "frontierPosition")} <= \
        {p.name for p in results.iterdir()}
