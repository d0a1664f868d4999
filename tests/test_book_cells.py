"""The book form of the chapters: papermill's injected cell removed, glued numbers that
MyST-NB can format, runtime tables at three significant figures with the ratio explained."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dyncompare import book_cells, reporting


def _executed(tmp_path, cells):
    path = tmp_path / "nb.ipynb"
    path.write_text(json.dumps({"cells": cells, "metadata": {}, "nbformat": 4, "nbformat_minor": 5}))
    return path


def test_tag_for_book_removes_only_the_injected_parameters_cell_and_is_idempotent(tmp_path):
    cells = [
        {"cell_type": "code", "metadata": {"tags": ["parameters"]}, "source": "dt = 10.0", "outputs": []},
        {"cell_type": "code", "metadata": {"tags": ["injected-parameters"]}, "source": "dt = 5.0", "outputs": []},
        {"cell_type": "code", "metadata": {}, "source": "x = 1", "outputs": []},
    ]
    path = _executed(tmp_path, cells)
    assert book_cells.tag_for_book(path) == 1
    tags = [c["metadata"].get("tags", []) for c in json.loads(path.read_text())["cells"]]
    assert tags == [["parameters"], ["injected-parameters", "remove-cell"], []]
    assert book_cells.tag_for_book(path) == 1
    assert json.loads(path.read_text())["cells"][1]["metadata"]["tags"] == ["injected-parameters", "remove-cell"]


def test_notebook_runner_tags_the_executed_copy(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    from dyncompare import notebook_runner

    params = nbformat.v4.new_code_cell("x = 1")
    params.metadata["tags"] = ["parameters"]
    nb = nbformat.v4.new_notebook(cells=[params, nbformat.v4.new_code_cell("y = x + 1")], metadata={
        "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
        "language_info": {"name": "python"}})
    source = tmp_path / "probe.ipynb"
    nbformat.write(nb, source)
    out = notebook_runner.run_notebook(source, tmp_path / "out" / "probe.ipynb", {"x": 2})
    cells = json.loads(out.read_text())["cells"]
    injected = [c for c in cells if "injected-parameters" in c["metadata"].get("tags", [])]
    assert len(injected) == 1 and "remove-cell" in injected[0]["metadata"]["tags"]
    assert "remove-cell" not in cells[0]["metadata"]["tags"]


@pytest.mark.parametrize("value, expected", [
    (np.float64(0.5), 0.5), (np.int64(7), 7), (np.array(2.5), 2.5), (3, 3), ("text", "text"), (True, True),
])
def test_glued_values_are_plain_python_literals(value, expected):
    out = book_cells.plain(value)
    assert out == expected and type(out) is type(expected)
    # MyST-NB formats the text/plain repr through literal_eval: it must be a literal
    assert repr(out) in (repr(expected),)


def test_glue_refuses_an_array():
    with pytest.raises(TypeError, match="number or a string"):
        book_cells.plain(np.zeros(3))


def test_admonition_is_a_myst_directive_and_checks_its_kind():
    text = book_cells.admonition("warning", "Not run", "body")
    assert text.startswith("```{admonition} Not run\n:class: warning\n") and text.rstrip().endswith("```")
    with pytest.raises(ValueError, match="'kind'"):
        book_cells.admonition("shout", "x", "y")


@pytest.mark.parametrize("value, text", [
    (0.000215368, "0.000215"), (0.05, "0.0500"), (12.3456, "12.3"), (1234.5, "1230"), (9.996, "10.0"),
    (0.0, "0"), (1.0e-7, "1.00e-07"), (-1.32, "-1.32"), (123456789.0, "1.23e+08"),
])
def test_three_significant_figures(value, text):
    assert reporting.significant(value) == text


def _scenario_csv(tmp_path, sidecar: bool):
    csv_path = tmp_path / "scenarioX_runtime.csv"
    csv_path.write_text('Case,BSM [s],MuJoCo [s],Speedup (BSM/MuJoCo)\n"Two-body orbit (2 orbits, dt=10 s)",0.0002,0.0235,0.01\n')
    if sidecar:
        (tmp_path / "scenarioX_runtime.json").write_text(json.dumps({"header": "Case", "rows": [
            {"case": "Two-body orbit (2 orbits, dt=10 s)", "bsm_s": 0.00021536, "mujoco_s": 0.0235287, "steps": 1164,
             "trials": 5}]}))
    return csv_path


def test_book_runtime_table_takes_the_unrounded_medians_and_adds_the_inverse(tmp_path):
    csv_path = _scenario_csv(tmp_path, sidecar=True)
    before = csv_path.read_text()
    table = reporting.runtime_table(csv_path, book=True)
    row = [line for line in table.splitlines() if line.startswith("| Two-body")][0]
    assert row == "| Two-body orbit (2 orbits, dt=10 s) | 0.000215 | 0.0235 | 0.00915 | 109 |"
    assert "| Case | BSM [s] | MuJoCo [s] | Speedup (BSM/MuJoCo) | MuJoCo/BSM |" in table
    assert "BSM time divided by the MuJoCo time" in table and reporting.CSV_PRECISION_NOTE not in table
    assert csv_path.read_text() == before  # the CSV (the contract) is not touched
    assert reporting.runtime_table(csv_path) == reporting.markdown_table(
        ["Case", "BSM [s]", "MuJoCo [s]", "Speedup (BSM/MuJoCo)"],
        [["Two-body orbit (2 orbits, dt=10 s)", "0.0002", "0.0235", "0.01"]])


def test_book_runtime_table_without_the_medians_says_it_shows_the_csv_rounding(tmp_path):
    table = reporting.runtime_table(_scenario_csv(tmp_path, sidecar=False), book=True)
    # the CSV's digits, not padded to a precision it does not have; the inverse from them
    assert "| Two-body orbit (2 orbits, dt=10 s) | 0.0002 | 0.0235 | 0.01 | 120 |" in table
    assert reporting.CSV_PRECISION_NOTE in table


def test_book_runtime_table_of_the_basilisk_benchmark(tmp_path):
    csv_path = tmp_path / "basilisk_runtime.csv"
    csv_path.write_text("Case,BSM (ours) [s],Basilisk spacecraft [s],MuJoCo (ours) [s],Basilisk MJScene [s],"
                        "Speedup BSM (Basilisk/ours),Speedup MuJoCo (MJScene/ours)\n"
                        "scenarioCompareOrbit,0.0003,0.0120,0.0150,0.0163,40.00,1.09\n")
    (tmp_path / "basilisk_runtime.json").write_text(json.dumps({"cases": {"scenarioCompareOrbit": {
        "bsm_s": 0.000312, "basilisk_bsm_s": 0.01204, "mujoco_s": 0.01498, "basilisk_mjscene_s": 0.01631}}}))
    table = reporting.runtime_table(csv_path, book=True)
    assert "| scenarioCompareOrbit | 0.000312 | 0.0120 | 0.0150 | 0.0163 | 38.6 | 1.09 |" in table
    assert "above 1 ours is the faster one" in table
    assert reporting.BASILISK_RANGE_NOTE not in table  # no trials in the JSON: no range, no note


def test_book_runtime_table_of_the_basilisk_benchmark_shows_the_range_of_the_passes(tmp_path):
    """With each pass's ratio in the JSON (bench-basilisk), a ratio cell is the ratio of the
    medians, then the lowest and highest pass in one unbreakable bracket; the note says so."""
    csv_path = tmp_path / "basilisk_runtime.csv"
    csv_path.write_text("Case,BSM (ours) [s],Basilisk spacecraft [s],MuJoCo (ours) [s],Basilisk MJScene [s],"
                        "Speedup BSM (Basilisk/ours),Speedup MuJoCo (MJScene/ours)\n"
                        "scenarioCompareOrbit,0.0003,0.0120,0.0150,0.0163,40.00,1.09\n")
    (tmp_path / "basilisk_runtime.json").write_text(json.dumps({"cases": {"scenarioCompareOrbit": {
        "bsm_s": 0.000312, "basilisk_bsm_s": 0.01204, "mujoco_s": 0.01498, "basilisk_mjscene_s": 0.01631,
        "speedup_bsm_trials": [36.01, 41.27, 38.6], "speedup_mujoco_trials": [1.2, 0.98, 1.09]}}}))
    table = reporting.runtime_table(csv_path, book=True)
    span = reporting.NUMBER_SPAN
    assert (f"| scenarioCompareOrbit | 0.000312 | 0.0120 | 0.0150 | 0.0163 | {span.format('38.6 (36.0–41.3)')} | "
            f"{span.format('1.09 (0.980–1.20)')} |") in table
    assert reporting.BASILISK_RANGE_NOTE in table


def test_book_runtime_table_of_a_chain_case_shows_ours_over_mujocos_stages(tmp_path):
    """A FlexPanels row of bench-basilisk: the NDOF columns and, last, our MuJoCo engine over
    MuJoCo's stages alone (the median of its passes, their range), explained under the table;
    a row without chains keeps its "-" cells."""
    from dyncompare.reference.basilisk_benchmark import HEADER  # noqa: PLC0415

    csv_path = tmp_path / "basilisk_runtime.csv"
    csv_path.write_text(",".join(HEADER) + "\n"
                        "scenarioCompareFlexPanels N=16,0.0093,0.2400,0.0247,0.0640,25.81,2.59,0.3300,35.48,1.003\n"
                        "scenarioCompareOrbit,0.0003,0.0120,0.0150,0.0163,40.00,1.09,-,-,-\n")
    (tmp_path / "basilisk_runtime.json").write_text(json.dumps({"cases": {
        "scenarioCompareFlexPanels N=16": {
            "bsm_s": 0.0093, "basilisk_bsm_s": 0.24, "mujoco_s": 0.0247, "basilisk_mjscene_s": 0.064,
            "basilisk_ndof_s": 0.33, "mujoco_over_stages": 1.0031, "mujoco_over_stages_trials": [0.902, 1.0031, 1.227]},
        "scenarioCompareOrbit": {"bsm_s": 0.000312, "basilisk_bsm_s": 0.01204, "mujoco_s": 0.01498,
                                 "basilisk_mjscene_s": 0.01631}}}))
    table = reporting.runtime_table(csv_path, book=True)
    flex = next(line for line in table.splitlines() if line.startswith("| scenarioCompareFlexPanels N=16"))
    assert flex.endswith(f"| {reporting.NUMBER_SPAN.format('1.00 (0.902–1.23)')} |")
    assert "| scenarioCompareOrbit | 0.000312 | 0.0120 | 0.0150 | 0.0163 | 38.6 | 1.09 | - | - | - |" in table
    assert "MuJoCo's own C stages alone" in table  # the chain note explains the column


def test_book_runtime_table_of_another_csv_rounds_its_numbers(tmp_path):
    csv_path = tmp_path / "scaling_runtime.csv"
    csv_path.write_text("Panels,BSM (ours) [us/step],MuJoCo (ours) [us/step]\n1,5.234,38.612\n32,122.987,212.345\n")
    table = reporting.runtime_table(csv_path, book=True)
    assert "| 1 | 5.23 | 38.6 |" in table and "| 32 | 123 | 212 |" in table


def test_book_runtime_table_of_a_missing_csv_says_how_to_make_it(tmp_path):
    assert "make comparison-runtime-tables" in reporting.runtime_table(tmp_path / "none_runtime.csv", book=True)
