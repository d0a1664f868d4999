"""The studies' tasks on dask.distributed: placement by kernel group, and one way to run them.

A study (the dt sweep, the work-precision studies) is a list of independent task specs,
each a dict that a module-level ``run_task(spec)`` turns into a result dict. Every worker
process compiles the shared integrator loop once per kernel group it runs (an engine's
kernels under one scheme), so :func:`assign_workers` keeps each group on as few workers as
the balance allows, and :func:`run_tasks` runs the specs in this process or on a
``LocalCluster`` (or an existing scheduler), handing each result to a callback as it
arrives.

The ``LocalCluster`` of our engines' tasks is one of threads in this process
(``processes=False``): the integrator loops release the GIL (:func:`dyncompare.jit.jit`'s
``nogil``), so two workers propagate on two cores at once, and the cluster starts in a
fraction of a second with nothing to import or compile again, where worker processes take
seconds to start and stop and compile every loop once more each. Basilisk's tasks, whose
C++ engines hold the GIL, run on worker processes (``processes=True``).
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
import uuid
from typing import Any, Callable

Spec = dict[str, Any]


def assign_workers(specs: list[Spec], workers: list[str], group_of: Callable[[Spec], str],
                   compile_s_of: Callable[[Spec], float]) -> list[str]:
    """A worker for each task, keeping each kernel group on as few processes as the balance
    allows.

    A group costs its tasks (``spec["cost_estimate_s"]`` each) plus one compile
    (``compile_s_of`` its first task); a group above the fair share (total / workers) is split
    into as many parts (largest task first onto the lightest part); the parts go largest first
    onto the least-loaded worker.

    Returns
    -------
    list of str
        The worker of each spec, in the order of ``specs``.
    """
    groups: dict[str, list[int]] = {}
    for i, s in enumerate(specs):
        groups.setdefault(group_of(s), []).append(i)
    cost = [s["cost_estimate_s"] for s in specs]
    compile_s = {g: compile_s_of(specs[idx[0]]) for g, idx in groups.items()}
    share = (sum(cost) + sum(compile_s.values())) / len(workers)
    parts: list[tuple[float, list[int]]] = []
    for g, idx in groups.items():
        k = min(len(idx), max(1, math.ceil((sum(cost[i] for i in idx) + compile_s[g]) / share - 1e-9)))
        split: list[list[int]] = [[] for _ in range(k)]
        loads = [compile_s[g]] * k
        for i in sorted(idx, key=lambda i: -cost[i]):
            j = loads.index(min(loads))
            split[j].append(i)
            loads[j] += cost[i]
        parts.extend((load, part) for load, part in zip(loads, split) if part)
    parts.sort(key=lambda x: -x[0])
    load = {w: 0.0 for w in workers}
    out = [""] * len(specs)
    for part_cost, part in parts:
        w = min(workers, key=lambda w: load[w])
        load[w] += part_cost
        for i in part:
            out[i] = w
    return out


def rerun_key(workers: str) -> str:
    """The key, among a study's timings by worker count, of the main size's timing re-run
    (run after the other sizes, with the loops compiled)."""
    return f"{workers} (re-run)"


def compare_worker_counts(sweep_at: Callable[[int], tuple[Any, dict[str, Any]]], first: dict[str, Any],
                          compare_workers: list[int], scheduler: str | None,
                          same: Callable[[Any], bool]) -> tuple[dict[str, dict], dict[str, dict], bool | None, str | None]:
    """A study's sweep re-run at each ``compare_workers`` size, for its wall time.

    Parameters
    ----------
    sweep_at : callable
        ``sweep_at(n) -> (results, info)``: the whole sweep on a ``LocalCluster`` of ``n``
        workers.
    first : dict
        The run info of the study's own sweep (``mode``, ``workers``).
    compare_workers : list of int
        The sizes to compare (one already run is skipped).
    scheduler : str or None
        The study's scheduler: with one, nothing is re-run (the sizes are not ours to set).
    same : callable
        ``same(results)``: whether a re-run's results equal the first sweep's.

    Returns
    -------
    timings : dict
        Run info by size (``"in_process"`` or the worker count), the first sweep's first;
        when sizes were compared on a ``LocalCluster``, the main size once more under
        :func:`rerun_key`: the first sweep compiled the loops a fresh machine lacks, the
        re-runs at the other sizes loaded them, so the main size is timed again.
    warm : dict
        Run info by size, each timed with the loops compiled (the re-run for the main size).
    identical : bool or None
        Every re-run gave the first sweep's results (None: nothing re-run).
    note : str or None
        Why nothing was compared, if so.
    """
    main = "in_process" if first["mode"] == "in_process" else str(first["workers"])
    timings = {main: first}
    identical = None
    note = None
    if scheduler is not None and compare_workers:
        note = "compare_workers skipped: the sweep ran on an external scheduler"
    else:
        for n in compare_workers:
            if str(n) in timings:
                continue
            other, info = sweep_at(n)
            timings[str(n)] = info
            identical = same(other) if identical is None else identical and same(other)
    warm = dict(timings)
    if len([k for k in timings if k.isdigit()]) > 1 and first["mode"] == "local_cluster":
        _, info = sweep_at(first["workers"])
        timings[rerun_key(main)] = warm[main] = info
    return timings, warm, identical, note


def worker_id() -> str:
    """Who runs the current task: ``"<pid>:<thread name>"`` (one thread per worker, so a
    dask worker of either kind, or this process when the tasks run here)."""
    return f"{os.getpid()}:{threading.current_thread().name}"


def run_tasks(run_task: Callable[[Spec], dict[str, Any]], specs: list[Spec], n_workers: int, scheduler: str | None,
              callback: Callable[[dict[str, Any]], None], *, assign: Callable[[list[Spec], list[str]], list[str]],
              key_of: Callable[[Spec], str], what: str, processes: bool = False) -> dict[str, Any]:
    """Run ``run_task`` on every spec and hand each result to ``callback`` as it completes.

    Parameters
    ----------
    run_task : callable
        Module-level (picklable) function of one spec.
    n_workers : int
        ``0`` without ``scheduler``: in this process, in order. Otherwise the size of the
        ``LocalCluster`` started here (one thread per worker, work stealing off: it would
        move tasks away from the worker that has their group compiled).
    scheduler : str, optional
        Address of an existing dask scheduler (its workers are used as they are).
    assign : callable
        ``assign(specs, worker_addresses) -> worker of each spec`` (a placement preference:
        a task still runs if its worker is gone).
    key_of : callable
        A readable, unique dask key prefix of a spec.
    what : str
        The study, for the error message when dask is missing.
    processes : bool
        The ``LocalCluster``'s workers are processes (tasks that hold the GIL: Basilisk's)
        or threads of this process (default: tasks whose propagation releases it).

    Returns
    -------
    dict
        ``wall_s`` (tasks), ``startup_s`` and ``teardown_s`` (cluster), ``workers``,
        ``mode`` (``in_process``, ``local_cluster`` or ``scheduler``).
    """
    if scheduler is None and n_workers == 0:
        start = time.perf_counter()
        for spec in specs:
            callback(run_task(spec))
        return {"wall_s": time.perf_counter() - start, "startup_s": 0.0, "teardown_s": 0.0, "workers": 0,
                "mode": "in_process"}
    try:
        import distributed  # noqa: F401, PLC0415
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(f"the {what}'s workers need dask.distributed: pip install 'dask[distributed]' "
                          "(or n_workers=0 to run in this process)") from exc
    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)  # until the cluster is gone (its teardown heartbeats too)
    try:
        return _run_on_cluster(run_task, specs, n_workers, scheduler, callback, assign, key_of, processes)
    finally:
        quiet.setLevel(level)


def _run_on_cluster(run_task, specs, n_workers, scheduler, callback, assign, key_of, processes) -> dict[str, Any]:
    """:func:`run_tasks` on a dask cluster (its arguments; distributed's log already quiet)."""
    import dask  # noqa: PLC0415
    from distributed import Client, LocalCluster, as_completed  # noqa: PLC0415

    start = time.perf_counter()
    cluster = None
    if scheduler is None:
        with dask.config.set({"distributed.scheduler.work-stealing": False}):
            # threads: a worker's heartbeat can time out while numba compiles a loop with the
            # GIL held (the workers share this process's event loop); distributed logs that as
            # an ERROR into the notebook although the worker carries on and its tasks complete.
            # A task that really fails reaches us as its future's exception, not as a log line.
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes,
                                   dashboard_address=None, silence_logs=logging.CRITICAL)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        if cluster is not None:
            client.wait_for_workers(n_workers)
        startup = time.perf_counter() - start
        addresses = sorted(client.scheduler_info()["workers"])
        if not addresses:
            raise RuntimeError(f"the dask scheduler {scheduler!r} has no workers")
        t0 = time.perf_counter()
        tag = uuid.uuid4().hex[:8]
        futures = [client.submit(run_task, s, key=f"{key_of(s)}-{tag}", pure=False, priority=len(specs) - i,
                                 workers=[w], allow_other_workers=True)
                   for i, (s, w) in enumerate(zip(specs, assign(specs, addresses)))]
        for _, res in as_completed(futures, with_results=True):
            callback(res)
        wall = time.perf_counter() - t0
    finally:
        t_close = time.perf_counter()
        client.close()
        if cluster is not None:
            cluster.close()
    return {"wall_s": wall, "startup_s": startup, "teardown_s": time.perf_counter() - t_close,
            "workers": len(addresses), "mode": "local_cluster" if scheduler is None else "scheduler"}
