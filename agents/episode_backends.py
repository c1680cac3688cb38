"""Episodes of ``iceship evaluate`` and ``iceship benchmark`` in parallel: a process pool or Ray.

Both commands hand their episodes to :func:`run_logged`, which runs the ones not yet in the
run's episode log (:mod:`agents.episode_log`) through :func:`sim.study.backends.map_cases`
(the sweep's backends: ``"process"``, a pool of worker processes here, or ``"ray"``, one Ray
task of one CPU with ``NUMBA_NUM_THREADS=1`` per episode, on a local instance bound to
127.0.0.1 without a dashboard or on a cluster at ``address``; the kernels are compiled or
loaded in this process first). Each episode is written to the log as it finishes; a failed
episode does not stop the others and comes back as text
(:class:`sim.study.backends.CaseFailure`), all failures raised together at the end
(:class:`sim.study.backends.CasesFailed`). Every episode is independent and seeded, so the
results do not depend on the backend or on the number of workers.

:class:`agents.evaluate.EvalEpisode` and :func:`agents.evaluate.run_eval_episode` are one
episode of ``iceship evaluate`` (the env and the agent built in the worker from their names).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from sim.study.backends import warm_numba

#: The backends of ``--backend`` (:data:`sim.study.backends.BACKENDS`, written out so that
#: ``--help`` imports nothing; a test checks that they agree).
EPISODE_BACKENDS = ("process", "ray")


def run_logged(
    fn: Callable[[Any], Any],
    cases: Sequence[Any],
    keys: Sequence[Any],
    log: Any = None,
    *,
    record: Callable[[int, Any], Any] | None = None,
    backend: str = "process",
    workers: int = 1,
    address: str | None = None,
    desc: str = "",
    quiet: bool = False,
    warm: Callable[[], None] | None = warm_numba,
) -> list[Any]:
    """Run ``fn`` on every case not in ``log``; each result logged as it finishes.

    Args:
        fn: a top-level function of one case (pickled to the workers).
        cases: the cases.
        keys: each case's key in the log (what its result depends on), as ``cases``.
        log: an :class:`agents.episode_log.EpisodeLog` (its finished cases are taken, not
            run), or None (every case runs, nothing is written).
        record: ``record(k, result)``: what of case ``k``'s result is logged and returned
            (called in this process as the result arrives); None: the result.
        backend: ``"process"`` or ``"ray"`` (:func:`sim.study.backends.map_cases`).
        workers: worker processes, or the CPUs of a local Ray instance (>= 1); a cluster's
            CPUs set the parallelism with ``address``.
        address: a running Ray cluster ``HOST:PORT`` (``backend="ray"``); None: local.
        desc: the progress bar's label.
        quiet: no progress bar.
        warm: called in this process before the first case (default: the kernels
            compiled or loaded from numba's cache, so that the workers load them); None:
            nothing.

    Returns:
        The results in the order of ``cases`` (a logged case: its record as it reads back
        from the log).

    Raises:
        sim.study.backends.CasesFailed: some cases failed (their parameters and errors as
            text); the others are in the log.
    """
    from sim.study.backends import CaseFailure, CasesFailed, map_cases

    results: list[Any] = [None if log is None else log.get(k) for k in keys]
    todo = [k for k, r in enumerate(results) if r is None]
    failures: list[CaseFailure] = []
    runs = map_cases(
        fn,
        [cases[k] for k in todo],
        backend=backend,
        workers=workers,
        address=address,
        desc=desc,
        quiet=quiet,
        warm=warm,
        keep_going=True,
    )
    for i, r in runs:
        if isinstance(r, CaseFailure):
            failures.append(r)
            continue
        k = todo[i]
        rec = r if record is None else record(k, r)
        results[k] = rec if log is None else log.append(keys[k], rec)
    if failures:
        raise CasesFailed(failures, len(todo))
    return results


def worker_agent(agent: str) -> str:
    """The agent as a worker is given it: a path that exists here made absolute.

    A worker (a Ray task above all) need not run in this process's working directory; a
    name (``"baseline"``) or a path not found here is passed as it is. The episode logs
    keep the agent as it was given.
    """
    from pathlib import Path

    p = Path(agent)
    return str(p.resolve()) if not p.is_absolute() and p.exists() else agent
