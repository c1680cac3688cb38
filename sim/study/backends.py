"""Run independent cases in parallel: a local process pool or Ray tasks (local or a cluster).

``map_cases(fn, cases, backend=...)`` yields ``(index, result)`` as each case finishes (not
in order), so a caller can write each row as it arrives; sort by index for the input order.
``fn(case)`` must be a top-level (picklable) function; each call is independent and
deterministic, so both backends give bitwise the same results for the same cases.

Ray is optional (``pip install -e .[ray]``) and imported only when ``backend="ray"``. Without
an address a local Ray instance is started on this machine, bound to the loopback
interface (127.0.0.1, no dashboard) and stopped afterwards; with ``address`` the tasks go to
a running cluster (``ray start --head``; see ``docs/scale-out.md``). Each task has one CPU
and runs with ``NUMBA_NUM_THREADS=1``.
"""

from __future__ import annotations

import os
import signal
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from ..checks import integer

BACKENDS = ("process", "ray")
#: The environment of every worker: one numba thread per case (the cases are the parallelism).
WORKER_ENV = {"NUMBA_NUM_THREADS": "1"}
#: Where a local Ray instance listens: this machine only.
LOCAL_RAY_HOST = "127.0.0.1"


@dataclass(frozen=True)
class CaseFailure:
    """A case whose function raised: the error as text, so that it crosses any process.

    The exception itself is not sent back (an exception class whose ``__init__`` takes other
    arguments than its message cannot be unpickled); its type name, message and the worker's
    traceback are.

    Attributes:
        index: the case's position in the cases.
        case: ``repr`` of the case (its parameters).
        type_name: the exception's class name (``"SimulationError"``).
        message: ``str`` of the exception.
        traceback: the worker's formatted traceback.
    """

    index: int
    case: str
    type_name: str
    message: str
    traceback: str

    def __str__(self) -> str:
        return f"case {self.index} {self.case}: {self.type_name}: {self.message}"


class CaseError(RuntimeError):
    """A case failed in a worker (:class:`CaseFailure`); the worker's traceback is attached."""

    def __init__(self, failure: CaseFailure) -> None:
        super().__init__(str(failure))
        self.failure = failure

    def __reduce__(self) -> tuple[Any, ...]:
        return (CaseError, (self.failure,))


class CasesFailed(RuntimeError):
    """Some cases failed; the others finished (and were kept by the caller)."""

    def __init__(self, failures: Sequence[CaseFailure], total: int) -> None:
        self.failures = list(failures)
        self.total = int(total)
        lines = [f"{len(self.failures)} of {total} cases failed:"]
        lines += [f"  {f}" for f in self.failures]
        super().__init__("\n".join(lines))

    def __reduce__(self) -> tuple[Any, ...]:
        return (CasesFailed, (self.failures, self.total))


def run_guarded(fn: Callable[[Any], Any], index: int, case: Any) -> Any:
    """``fn(case)``, or a :class:`CaseFailure` holding its error as text (in the worker)."""
    try:
        return fn(case)
    except Exception as e:  # noqa: BLE001 - every case error is reported, as text
        return CaseFailure(index, repr(case), type(e).__name__, str(e), traceback.format_exc())


#: prctl's option that sends the calling process a signal when its parent dies (Linux).
PR_SET_PDEATHSIG = 1


def worker_init(parent: int) -> None:
    """A pool worker's start: it dies with its parent, and leaves Ctrl-C to the parent.

    On Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` kills the worker when the parent process
    ends, however it ends (SIGKILL included); a parent gone before that call ends the worker
    at once. SIGINT is ignored: the parent stops the workers itself on an interrupt.

    Args:
        parent: the parent's process id.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the parent's cleanup still stops us
            pass
    if os.getppid() != parent:
        os._exit(1)


def warm_numba() -> None:
    """Compile (or load from numba's cache) the simulation's kernels in this process.

    One tiny simulation (0.02 s of the paper's reference case) before the workers start, so
    that they load the cache instead of compiling into it at the same time.
    """
    from ..params import Scenario
    from ..step.driver import Simulation

    Simulation(Scenario.paper_reference(), seed=0).run(0.02)


def map_cases(
    fn: Callable[[Any], Any],
    cases: Sequence[Any],
    *,
    backend: str = "process",
    workers: int | None = None,
    address: str | None = None,
    desc: str = "",
    quiet: bool = False,
    warm: Callable[[], None] | None = warm_numba,
    keep_going: bool = False,
) -> Iterator[tuple[int, Any]]:
    """Run ``fn`` on every case in parallel; yield ``(index, result)`` as each finishes.

    A generator: the checks, the warm-up and the cases start at the first ``next()``; a
    caller that stops early (``break``, an error) cancels the cases not yet run (Ray: not yet
    finished), and a local Ray instance started here is stopped.

    Args:
        fn: a top-level function of one case (pickled to the workers; Ray pickles it by
            value when its module is registered with ``cloudpickle.register_pickle_by_value``).
        cases: the cases (each picklable).
        backend: ``"process"`` (a ``ProcessPoolExecutor`` on this machine) or ``"ray"``
            (one Ray task of one CPU per case).
        workers: parallel workers (processes, or the CPUs of a local Ray instance); None:
            ``os.cpu_count()``. Ignored with ``address`` (the cluster's CPUs count).
        address: a running Ray cluster (``"HOST:PORT"`` or ``"auto"``); ``backend="ray"``
            only. None: a local Ray instance on 127.0.0.1, stopped when the cases are done.
        desc: the progress bar's label.
        quiet: no progress bar.
        warm: called once in this process before any worker starts (default
            :func:`warm_numba`); None: nothing.
        keep_going: a failed case yields ``(index, CaseFailure)`` and the other cases go
            on; False: the first failure stops the map and is raised.

    Yields:
        ``(index, result)``: the case's position in ``cases`` and ``fn(cases[index])``, in
        the order the cases finish.

    Raises:
        ValueError: an unknown backend, ``workers < 1``, or ``address`` with the process
            backend.
        ImportError: ``backend="ray"`` and Ray is not installed.
        RuntimeError: a local Ray instance came up on another address than 127.0.0.1
            (see :func:`ray_init`).
        CaseError: the first error raised by ``fn`` in a case (without ``keep_going``),
            with the case's parameters, the error's type and message and the worker's
            traceback.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    n_workers = max(1, os.cpu_count() or 1) if workers is None else integer("workers", workers, 1)
    if address is not None and backend != "ray":
        raise ValueError(f"address={address!r} needs backend='ray' (--backend ray)")
    cases = list(cases)
    run = _ray_map if backend == "ray" else _process_map
    if backend == "ray":  # the clear error before the warm-up spends time
        import_ray(local=on_loopback(address))
    if warm is not None and cases:
        warm()
    from tqdm.auto import tqdm

    with tqdm(total=len(cases), desc=desc or backend, disable=quiet) as bar:
        for i, r in run(fn, cases, n_workers, address):
            bar.update(1)
            if isinstance(r, CaseFailure) and not keep_going:
                raise CaseError(r)
            yield i, r


def _process_map(
    fn: Callable[[Any], Any], cases: list[Any], workers: int, address: str | None
) -> Iterator[tuple[int, Any]]:
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ex = ProcessPoolExecutor(
        max_workers=min(workers, max(1, len(cases))),
        initializer=worker_init,
        initargs=(os.getpid(),),
    )
    try:
        futures = {ex.submit(run_guarded, fn, i, c): i for i, c in enumerate(cases)}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in sorted(done, key=futures.__getitem__):
                yield futures[f], f.result()
    except BaseException:  # an interrupt, an early stop, a broken pool: stop the workers now
        stop_pool(ex)
        raise
    ex.shutdown(wait=True)


def stop_pool(ex: Any, timeout: float = 5.0) -> None:
    """Kill a ``ProcessPoolExecutor``'s workers and shut it down without waiting for its cases.

    A second Ctrl-C meanwhile is ignored (the cleanup takes well under a second), so that
    it cannot leave a worker behind or hang in the executor's shutdown.
    """
    main = _in_main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        procs = list((getattr(ex, "_processes", None) or {}).values())
        for p in procs:
            if p.is_alive():
                p.kill()
        for p in procs:
            p.join(timeout)
        ex.shutdown(wait=False, cancel_futures=True)
    finally:
        if main:
            signal.signal(signal.SIGINT, old)


def _in_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


#: Set before Ray is imported for a local instance: Ray's node address is then 127.0.0.1
#: (Ray otherwise replaces a loopback ``_node_ip_address`` by the machine's own address,
#: and its servers listen on every interface), and no usage statistics are sent.
LOCAL_RAY_ENV = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_USAGE_STATS_ENABLED": "0"}


def on_loopback(address: str | None) -> bool:
    """Whether Ray runs on this machine's loopback interface (127.0.0.1).

    True for no address (a local instance) and for a head started on 127.0.0.1 (``ray start
    --head --node-ip-address=127.0.0.1`` with :data:`LOCAL_RAY_ENV` set), whose address the
    driver must not replace by the machine's own.
    """
    if address is None:
        return True
    return address.rsplit(":", 1)[0].strip("[]") in ("127.0.0.1", "localhost", "::1")


def import_ray(local: bool = False) -> Any:
    """Import Ray (a clear error naming the extra when it is missing).

    Args:
        local: a local instance will be started: set :data:`LOCAL_RAY_ENV` first (it acts
            only if Ray is not imported yet; :func:`ray_init` checks the result).
    """
    import importlib.util

    if importlib.util.find_spec("ray") is None:
        raise ImportError("--backend ray needs Ray, which is not installed: pip install -e .[ray]")
    if local and "ray" not in sys.modules:
        for k, v in LOCAL_RAY_ENV.items():
            os.environ.setdefault(k, v)
    import ray

    return ray


def local_ray_init_kwargs(workers: int) -> dict[str, Any]:
    """The ``ray.init`` arguments of a local instance: ``workers`` CPUs, loopback only.

    With :data:`LOCAL_RAY_ENV` set before Ray is imported, the node's address is
    127.0.0.1 and its servers (GCS, raylet, object manager, workers, runtime-env agent)
    listen there only; no dashboard is started.
    """
    return {
        "address": "local",  # a new instance, never one found running on this machine
        "num_cpus": int(workers),
        "include_dashboard": False,
        "_node_ip_address": LOCAL_RAY_HOST,
        "runtime_env": {"env_vars": dict(WORKER_ENV)},
        "log_to_driver": True,
    }


def ray_init(address: str | None, workers: int) -> bool:
    """Connect to the cluster at ``address``, or start a local loopback-only Ray instance.

    Args:
        address: a running cluster (``"HOST:PORT"``, ``"auto"``); None: a local instance.
        workers: the CPUs of a local instance.

    Returns:
        True when this call started (or connected) Ray and the caller should shut it down;
        False when Ray was already initialised in this process (left as it is).

    Raises:
        RuntimeError: a local instance that is not bound to 127.0.0.1 (Ray was imported
            before :data:`LOCAL_RAY_ENV` could be set); it is shut down first.
    """
    ray = import_ray(local=on_loopback(address))
    if ray.is_initialized():
        return False
    if address is not None:
        ray.init(address=address, runtime_env={"env_vars": dict(WORKER_ENV)})
        return True
    ray.init(**local_ray_init_kwargs(workers))
    node_ip = ray.util.get_node_ip_address()
    if node_ip != LOCAL_RAY_HOST:
        ray.shutdown()
        raise RuntimeError(
            f"local Ray came up on {node_ip}, not {LOCAL_RAY_HOST}: set "
            + ", ".join(f"{k}={v}" for k, v in LOCAL_RAY_ENV.items())
            + " before Ray is imported"
        )
    return True


def _ray_map(
    fn: Callable[[Any], Any], cases: list[Any], workers: int, address: str | None
) -> Iterator[tuple[int, Any]]:
    ray = import_ray()
    started = ray_init(address, workers)
    pending: list[Any] = []
    try:
        task = ray.remote(num_cpus=1)(run_guarded)
        refs = {task.remote(fn, i, c): i for i, c in enumerate(cases)}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for r in done:
                yield refs[r], ray.get(r)
    finally:
        for r in pending:  # a caller that stopped early: drop the cases not yet run
            ray.cancel(r, force=True)
        if started:
            ray.shutdown()
