"""The public functions of a Pareto study module, bound to its :class:`~.pareto.Study`.

Every study module (:mod:`.pareto_rw_panels`, :mod:`.pareto_flex_panels`) offers the
scenario-style ``validate_parameters``, ``run`` and ``check``; they differ only in the
study, so each module binds them once::

    validate_parameters, run, check = pareto_module.functions(STUDY)
"""

from __future__ import annotations

from typing import Any, Callable

from . import pareto


def functions(study: pareto.Study) -> tuple[Callable[..., dict[str, Any]], Callable[..., Any], Callable[..., None]]:
    """``validate_parameters``, ``run`` and ``check`` of ``study``, named as functions of
    ``study.module`` (so they document, pickle and import as that module's own)."""

    def validate_parameters(**params: Any) -> dict[str, Any]:
        """Defaults filled in and every value checked (``ValueError`` naming the parameter)."""
        return pareto.validate_parameters(study, params)

    def run(save_json: bool = True, results_dir=None, **params: Any):
        """Run the study (:func:`.pareto.run`)."""
        return pareto.run(study, save_json, results_dir, **params)

    def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
        """The study's checks (:func:`.pareto.check`)."""
        pareto.check(study, summary, p)

    for f in (validate_parameters, run, check):
        f.__module__ = study.module
        f.__qualname__ = f.__name__
    return validate_parameters, run, check
