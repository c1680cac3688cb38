"""Run directories of ``iceship evaluate`` and ``iceship benchmark``: nothing lost, nothing mixed.

A run directory holds ``run.json`` (the command and the flags it ran with) and
``episodes.jsonl``: one JSON line per finished episode, appended (and flushed to disk) as
each episode completes, so that an interrupted run keeps every finished episode. A line's
``key`` holds everything the episode's result depends on (agent, seed, configuration), so
``--resume DIR`` reuses exactly the episodes the run would compute and runs the others; the
results equal an uninterrupted run's. A directory that holds an earlier run is refused
unless it is resumed, so that no result is silently replaced.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

#: The run's command and flags.
RUN_FILE = "run.json"
#: One JSON line per finished episode.
LOG_FILE = "episodes.jsonl"


def _canonical(value: Any) -> Any:
    """``value`` as it reads back from JSON (tuples become lists, numpy scalars numbers)."""
    return json.loads(json.dumps(value, default=_jsonable))


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON-able: {type(value).__name__}")


class EpisodeLog:
    """The finished episodes of a run directory (``episodes.jsonl``), appended one a line.

    Each line is written with one ``write`` on a file opened for appending, then flushed
    and ``fsync``-ed; a last line cut short (the process killed while writing it) is
    dropped when the log is opened.

    Args:
        path: the log file (made when the first episode is appended).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.records: dict[str, dict[str, Any]] = {}
        if not self.path.exists():
            return
        raw = self.path.read_bytes()
        keep = raw[: raw.rfind(b"\n") + 1]  # a last line without its end was cut short
        if len(keep) != len(raw):
            with open(self.path, "r+b") as f:
                f.truncate(len(keep))
        for n, line in enumerate(keep.decode().splitlines(), 1):
            try:
                rec = json.loads(line)
                key = rec.pop("key")
            except (json.JSONDecodeError, KeyError, AttributeError, TypeError):
                raise ValueError(f"{self.path} line {n} is not an episode record") from None
            self.records[self.key(key)] = rec

    @staticmethod
    def key(key: Any) -> str:
        """The log's text form of an episode's key (JSON, sorted keys)."""
        return json.dumps(_canonical(key), sort_keys=True)

    def get(self, key: Any) -> dict[str, Any] | None:
        """The record of the finished episode ``key``, or None."""
        return self.records.get(self.key(key))

    def append(self, key: Any, record: dict[str, Any]) -> dict[str, Any]:
        """Write one finished episode; return its record as it reads back from the log.

        The caller keeps the returned record (not its own), so that an uninterrupted run and
        a resumed one hold the same values and types.
        """
        rec = _canonical(record)
        line = json.dumps({"key": _canonical(key), **rec}) + "\n"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            data = line.encode()
            if os.write(fd, data) != len(data):
                raise OSError(f"{self.path}: episode record written in part")
            os.fsync(fd)
        except OSError as e:
            raise OSError(e.errno, f"{self.path} could not be written: {e.strerror or e}") from e
        finally:
            os.close(fd)
        self.records[self.key(key)] = rec
        return rec


def history_record(h: dict[str, np.ndarray]) -> dict[str, list[float]]:
    """An episode's history (arrays per step) as lists, for its log record."""
    return {k: np.asarray(v, dtype=float).tolist() for k, v in h.items()}


def history_arrays(h: dict[str, list[float]]) -> dict[str, np.ndarray]:
    """A logged history back as float arrays."""
    return {k: np.asarray(v, dtype=float) for k, v in h.items()}


#: Files that mark a directory (or an agent's sub-directory) as holding an earlier run's results.
RESULT_FILES = (LOG_FILE, "benchmark.json", "metrics.json", "comparison.md")


def earlier_results(directory: Path) -> list[str]:
    """The result files of an earlier run in ``directory`` and its sub-directories.

    A ``run.json`` alone (a run that stopped before its first episode) is not a result.
    """
    found = [f for f in RESULT_FILES if (directory / f).exists()]
    if directory.is_dir():
        for sub in sorted(p for p in directory.iterdir() if p.is_dir()):
            found += [f"{sub.name}/{f}" for f in RESULT_FILES if (sub / f).exists()]
    return found


def read_run(directory: str | Path, command: str) -> dict[str, Any]:
    """The flags recorded in ``DIR/run.json`` of an earlier ``command``.

    Raises:
        ValueError: naming ``--resume``, when DIR holds no run of this command.
    """
    p = Path(directory) / RUN_FILE
    if not p.is_file():
        raise ValueError(f"--resume {str(directory)!r}: no {RUN_FILE} there (not a {command} run)")
    try:
        run = json.loads(p.read_text())
        if run["command"] != command:
            raise ValueError(
                f"--resume {str(directory)!r}: a {run['command']} run, not a {command} run"
            )
        return dict(run["args"])
    except (json.JSONDecodeError, KeyError, TypeError):
        raise ValueError(f"--resume: {p} is not a run record") from None


def start_run(directory: str | Path, command: str, args: dict[str, Any], resume: bool) -> None:
    """Check a run directory and record the run's flags (``run.json``, written atomically).

    Args:
        directory: the output directory (made by the caller).
        command: ``"evaluate"`` or ``"benchmark"``.
        args: the flags that decide the results (JSON-able).
        resume: the run continues the one in ``directory`` (its flags, checked by
            :func:`resume_args`).

    Raises:
        ValueError: without ``resume``, ``directory`` holds results of an earlier run.
    """
    from sim.study.outputs import write_atomic

    d = Path(directory)
    if not resume:
        found = earlier_results(d)
        if found:
            same = (d / RUN_FILE).is_file() and _recorded(d) == (command, _canonical(args))
            what = f"this {command}'s results" if same else "results of other settings"
            raise ValueError(
                f"--out {str(d)!r} holds {what} ({', '.join(found)}): continue that run with "
                f"--resume {str(d)!r}, or use an empty directory"
            )
    record = {"command": command, "args": _canonical(args)}
    write_atomic(d / RUN_FILE, json.dumps(record, indent=1, sort_keys=True) + "\n")


def _recorded(d: Path) -> tuple[str, Any] | None:
    try:
        run = json.loads((d / RUN_FILE).read_text())
        return run.get("command"), run.get("args")
    except (json.JSONDecodeError, OSError, AttributeError):
        return None


def resume_args(args: Any, defaults: dict[str, Any], command: str) -> None:
    """Set the flags of ``args`` (an argparse namespace) to those of the run in ``args.resume``.

    A flag left at its default takes the recorded value; a flag given with another value
    than the recorded one is refused. ``args.out`` becomes the resumed directory.

    Raises:
        ValueError: naming the flags that differ from the run's own, or ``--out``.
    """
    recorded = read_run(args.resume, command)
    if args.out != defaults.get("out") and Path(args.out) != Path(args.resume):
        raise ValueError("--resume DIR writes into DIR: drop --out")
    clash = []
    for k, v in recorded.items():
        now = _canonical(getattr(args, k, None))
        if now != _canonical(defaults.get(k)) and now != v:
            clash.append(f"--{k.replace('_', '-')} ({now!r}, the run's: {v!r})")
        setattr(args, k, v)
    if clash:
        raise ValueError(
            f"--resume continues a {command} with its own flags; drop {', '.join(clash)}"
        )
    args.out = args.resume


def agent_dirs(agents: Sequence[str]) -> list[str]:
    """Distinct output sub-directory names of several agents.

    A name ("baseline") is itself; a model path is its file's stem, and paths whose stems
    agree (``a/model.zip``, ``b/model.zip``) are told apart by their parent directories
    (``a-model``, ``b-model``), then, if still equal, by their position.
    """
    parts = [
        [a] if "/" not in a and not a.endswith(".zip") else [*Path(a).parent.parts, Path(a).stem]
        for a in agents
    ]
    names = [p[-1] for p in parts]
    depth = 1
    while len(set(names)) < len(names) and depth < max(len(p) for p in parts):
        depth += 1
        dup = {n for n in names if names.count(n) > 1}
        names = [
            "-".join(p[-depth:]).replace("/", "") if n in dup else n
            for n, p in zip(names, parts, strict=True)
        ]
    if len(set(names)) < len(names):
        names = [f"{k}-{n}" for k, n in enumerate(names)]
    return names
