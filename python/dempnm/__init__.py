"""dempnm from Python: the CLI's commands, run in this process.

    import dempnm
    case = dempnm.defaults("prepare")            # every key of the case file, at its default
    summary = dempnm.run("prepare", case={"specimen.particles": 300}, out="runs/p300")
    r = dempnm.load("runs/p300")                 # r.summary (dict), r.tables (numpy columns)

`run` builds the argument vector that `dempnm COMMAND ...` gets (`arguments` shows it) and runs
that same code: the run folder, its files and summary.json are the CLI's, bit for bit, and an error
raises `dempnm.Error` with the CLI's message. The GIL is released during a run; Ctrl-C stops it
cleanly (a triaxial test writes its checkpoint first) and raises KeyboardInterrupt; the same call
again resumes it.
"""

import csv as _csv
import json as _json
import os as _os
import pathlib as _pathlib
import threading as _threading
import time as _time
from collections.abc import Mapping as _Mapping


def _choose_wait_policy():
    """How waiting OpenMP threads wait, chosen as the `dempnm` executable chooses it (apps/dempnm/
    main.cpp): libgomp's spin-then-sleep on an idle machine, a passive wait where other programs
    keep half a core or more busy. libgomp reads it when it is loaded, with the native module
    below. The results do not depend on it."""
    if "OMP_WAIT_POLICY" in _os.environ or "GOMP_SPINCOUNT" in _os.environ:
        return

    def sample():
        with open("/proc/stat") as f:
            v = [float(x) for x in f.readline().split()[1:9]]
        return sum(v) - v[3] - v[4], sum(v)  # busy (all but idle and iowait), total

    try:
        b0, t0 = sample()
        _time.sleep(0.1)
        b1, t1 = sample()
    except (OSError, ValueError, IndexError):
        return
    if t1 <= t0:
        return
    busy = (b1 - b0) / (t1 - t0) * (_os.cpu_count() or 1)
    if busy < 0.5:
        _os.environ["GOMP_SPINCOUNT"] = "300000"
    else:
        _os.environ["OMP_WAIT_POLICY"] = "passive"


_choose_wait_policy()

from . import _dempnm  # noqa: E402  (after the wait policy)
from ._dempnm import Error, InputError, NumericalError  # noqa: E402

for _e in (Error, InputError, NumericalError):
    _e.__module__ = __name__  # "dempnm.InputError" in a traceback

__all__ = ["run", "defaults", "schema", "load", "arguments", "commands", "Run", "Error",
           "InputError", "NumericalError"]

# One run at a time in a process: the commands keep process-wide state (the thread count, the stop
# request, the progress sink), as the one command of a `dempnm` process does.
_one_run = _threading.Lock()

# A study starts `dempnm triaxial` for its tests: the executable built beside this module.
_dempnm.set_executable(_os.environ.get("DEMPNM_EXECUTABLE") or _dempnm.executable)


def commands():
    """The commands that read a case file (run, prepare, swrc, wet, triaxial, oedometer, study)."""
    return list(_dempnm.case_commands())


def schema(command="run"):
    """The case-file schema of `command`: one dict per key with its type, default, unit, allowed
    range or choices and a one-line doc (what `dempnm print-defaults COMMAND` prints)."""
    return list(_dempnm.schema(command))


def defaults(command="run"):
    """Every key of `command`'s case file with its default, as a flat dict keyed like `--set`
    ("specimen.particles": 20258, ...): the case `dempnm print-defaults COMMAND` prints."""
    return {s["key"]: s["default"] for s in _dempnm.schema(command)}


def _text(value):
    """A value as the command line writes it: true/false, the shortest exact repr of a float,
    a list as comma-separated numbers."""
    if getattr(value, "ndim", None) == 0:  # a numpy scalar
        value = value.item()
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (str, _os.PathLike)):
        return _os.fspath(value)
    if isinstance(value, (int, float)):
        return repr(value)
    try:
        return ",".join(_text(v) for v in value)
    except TypeError:
        return str(value)


def _flatten(case, prefix=""):
    """{"specimen": {"particles": 300}} and {"specimen.particles": 300} alike, as dotted keys."""
    out = []
    for key, value in case.items():
        key = prefix + str(key)
        if isinstance(value, _Mapping):
            out += _flatten(value, key + ".")
        else:
            out.append((key, value))
    return out


def arguments(command, case=None, out=None, threads=None, **options):
    """The command line (without `dempnm`) that `run` runs for these arguments: a case file path
    is the positional case, a dict becomes `--set KEY=VALUE` entries, every other keyword an
    option (`specimen="d"` is `--specimen d`, `quiet=True` is `--quiet`, False or None leaves it
    out, a list repeats it)."""
    args = [str(command)]
    if isinstance(case, _Mapping):
        for key, value in _flatten(case):
            args += ["--set", f"{key}={_text(value)}"]
    elif case is not None:
        args.append(_os.fspath(case))
    if out is not None:
        args += ["--out", _os.fspath(out)]
    if threads is not None:
        args += ["--threads", str(int(threads))]
    for name, value in options.items():
        flag = "--" + name.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            for v in value:
                args += [flag, _text(v)]
        else:
            args += [flag, _text(value)]
    return args


def run(command, case=None, out=None, threads=None, progress=None, **options):
    """Run `dempnm COMMAND` in this process and return its summary.json as a dict (None where the
    command writes none: --check, study --plan, bench, print-defaults).

    case: a case file (path) or a dict of keys (flat "section.key" or nested), given as --set.
    out: the run folder. threads: as --threads (default: as the CLI, all cores, or the command's
    own default). progress: a callable progress(stage, fraction, figures, done), called at most
    every 0.2 s per stage from the run's progress lines (also with quiet=True). Any other keyword
    is the command's option of that name (specimen=, suction=, particles=, seed=, jobs=,
    quiet=True, check=True, ...).

    Raises dempnm.InputError (bad input; the CLI's "dempnm: error: ..." message),
    dempnm.NumericalError or dempnm.Error (a failed run; the CLI's "dempnm: failed: ..."), or
    KeyboardInterrupt after Ctrl-C once the run has stopped cleanly: run the same call again to
    resume (a triaxial test from its checkpoint, a study from its finished stages and tests).
    Ctrl-C reaches a run on Python's main thread; a run on another thread is stopped by an
    exception from its progress callable. One run at a time in a process.
    """
    if progress is not None and not callable(progress):
        raise TypeError("progress: expected a callable progress(stage, fraction, figures, done)")
    args = arguments(command, case, out, threads, **options)
    if not _one_run.acquire(blocking=False):
        raise Error("dempnm.run: another run is in progress in this process (one at a time; a "
                    "study runs its tests in parallel itself: study.jobs)")
    try:
        _dempnm.run(args, progress)
    finally:
        _one_run.release()
    if out is None or options.get("check") or options.get("plan"):
        return None
    path = _pathlib.Path(out) / "summary.json"
    if not path.is_file():
        return None
    with open(path) as f:
        return _json.load(f)


def _column(values):
    """One CSV column as a numpy array: float64 where every entry is a number (an empty entry is
    NaN; steps and indices are exact up to 2**53), else text. Float whatever the entries look
    like, so that a column's type does not depend on its values (a suction of 20000 or 2.5e4)."""
    import numpy as np

    try:
        return np.array([float(v) if v != "" else float("nan") for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=str)


def read_table(path):
    """A CSV table of a run folder as a dict of columns (header name -> numpy array: float64, or
    text for a column of names)."""
    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    return {name: _column([r[k] if k < len(r) else "" for r in body])
            for k, name in enumerate(header)}


class _LazyFiles(_Mapping):
    """name -> content of the files of a folder tree, each read on first use."""

    def __init__(self, root, pattern, reader, strip):
        self._root = root
        self._reader = reader
        self._paths = {}
        for p in sorted(root.rglob(pattern)):
            name = p.relative_to(root).as_posix()
            self._paths[name[: -len(strip)] if strip and name.endswith(strip) else name] = p
        self._cache = {}

    def __getitem__(self, name):
        if name not in self._cache:
            self._cache[name] = self._reader(self._paths[name])
        return self._cache[name]

    def __iter__(self):
        return iter(self._paths)

    def __len__(self):
        return len(self._paths)

    def __repr__(self):
        return "{" + ", ".join(self._paths) + "}"


def _read_json(path):
    with open(path) as f:
        return _json.load(f)


class Run:
    """A run folder read back: `summary` (its summary.json, a dict; None if it has none),
    `tables` (every CSV file below it, named by its path without ".csv", e.g. "triaxial",
    "curves/preparation", "tests/s010kPa/triaxial", "tables/chi": a dict of numpy columns, read
    on first use) and `summaries` (every summary.json below it, named by its folder, "" for the
    run's own). `run["name"]` is `run.tables["name"]`."""

    def __init__(self, folder):
        self.path = _pathlib.Path(folder)
        if not self.path.is_dir():
            raise FileNotFoundError(f"{self.path}: not a run folder")
        self.tables = _LazyFiles(self.path, "*.csv", read_table, ".csv")
        self.summaries = _LazyFiles(self.path, "summary.json", _read_json, "summary.json")
        self.summaries._paths = {k.rstrip("/"): v for k, v in self.summaries._paths.items()}
        self.summary = self.summaries[""] if "" in self.summaries else None

    def __getitem__(self, name):
        return self.tables[name]

    def __repr__(self):
        return f"dempnm.Run({str(self.path)!r}, tables={self.tables!r})"


def load(folder):
    """Read a run folder (any command's): see Run."""
    return Run(folder)
