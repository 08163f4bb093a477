"""The Python module against the CLI: defaults() is print-defaults, a run gives the CLI's files bit
for bit, errors carry the CLI's messages, load() reads a run folder back, the GIL is released
during a run, progress reaches a callable, and Ctrl-C stops a triaxial test cleanly at a
checkpoint from which the same call resumes to the CLI's result.

Run by ctest (tests/CMakeLists.txt) with PYTHONPATH=<build>/python and Debian's python3."""

import json
import os
import signal
import subprocess
import threading
import time
import tomllib

import numpy as np
import pytest

import dempnm

EXE = os.environ.get("DEMPNM_EXECUTABLE") or dempnm._dempnm.executable

# A 300-sphere dense specimen (as tests/cli/cli_study_small.sh) and a short, fast shear.
PREPARE = {"specimen.particles": 300, "specimen.seed": 7, "compression.target_void_ratio": 0.0,
           "compression.final_unbalanced_force_ratio": 1e-2}
TRIAXIAL = {"triaxial.axial_strain_target": 0.006, "triaxial.inertial_number": 1e-2,
            "triaxial.critical_window": 0.002, "triaxial.output_strain_interval": 0.0005,
            "triaxial.checkpoint_strain_interval": 0.003,
            "triaxial.consolidation_max_steps": 6000, "triaxial.unbalanced_force_ratio": 0.05}


def cli(*args, check=True):
    r = subprocess.run([EXE, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"dempnm {' '.join(args)}: exit {r.returncode}\n{r.stderr}")
    return r


def untimed(d):
    """A summary without what legitimately differs between two runs of one case: wall times."""
    if isinstance(d, dict):
        return {k: untimed(v) for k, v in d.items() if "seconds" not in k}
    return d


def read(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("api")


@pytest.fixture(scope="module")
def specimens(work):
    """The same specimen prepared by Python, on a thread beside a main thread that keeps running
    (the GIL is released), and by the CLI."""
    py_dir, cli_dir = work / "spec_py", work / "spec_cli"
    calls, result, ticks = [], {}, [0]
    started = threading.Event()

    def record(*a):
        calls.append(a)
        started.set()

    def target():
        try:
            result["summary"] = dempnm.run("prepare", case=PREPARE, out=py_dir, threads=1,
                                           quiet=True, progress=record)
        except BaseException as e:  # noqa: B902 (reported by the test)
            result["error"] = e

    t = threading.Thread(target=target)
    t.start()
    if started.wait(60) and t.is_alive():  # a second run beside it is refused
        try:
            dempnm.run("prepare", check=True)
        except dempnm.Error as e:
            result["second"] = str(e)
    while t.is_alive():
        ticks[0] += 1
        time.sleep(0.005)
    t.join()
    if "error" in result:
        raise result["error"]
    sets = [a for k, v in PREPARE.items() for a in ("--set", f"{k}={v!r}")]
    cli("prepare", *sets, "--out", str(cli_dir), "--threads", "1", "--quiet")
    return {"py": py_dir, "cli": cli_dir, "summary": result["summary"], "calls": calls,
            "ticks": ticks[0], "second": result.get("second")}


def flatten(table, prefix=""):
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(flatten(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


@pytest.mark.parametrize("command", dempnm.commands())
def test_defaults_are_print_defaults(command):
    printed = flatten(tomllib.loads(cli("print-defaults", command).stdout))
    ours = dempnm.defaults(command)
    assert list(ours) == list(printed)
    for key, value in ours.items():
        assert type(value) is type(printed[key]) or isinstance(value, float), key
        assert value == pytest.approx(printed[key], rel=1e-15), key
    assert {s["key"] for s in dempnm.schema(command)} == set(ours)


def test_prepare_same_as_cli(specimens):
    py_dir, cli_dir = specimens["py"], specimens["cli"]
    with open(py_dir / "summary.json") as f:
        on_disk = json.load(f)
    assert specimens["summary"] == on_disk  # run() returns the folder's summary.json
    with open(cli_dir / "summary.json") as f:
        from_cli = json.load(f)
    assert untimed(on_disk) == untimed(from_cli)
    assert on_disk["particles"] == 300 and on_disk["threads"] == 1
    for name in ["packing.csv", "specimen.checkpoint", "curves/preparation.csv", "run.toml"]:
        assert read(py_dir / name) == read(cli_dir / name), name


def test_gil_released_and_progress(specimens):
    # The main thread ran its loop while the preparation ran on another thread.
    assert specimens["ticks"] > 20, specimens["ticks"]
    calls = specimens["calls"]
    assert calls, "no progress call"
    stages = {c[0] for c in calls}
    assert "prepare" in stages, stages
    assert all(0.0 <= c[1] <= 1.0 and isinstance(c[2], str) for c in calls)
    assert calls[-1][3] is True  # the final line
    assert "another run is in progress" in specimens["second"], specimens["second"]


def test_errors_carry_the_cli_messages(work):
    cases = [
        ("prepare", {"case": {"contact.friction": "abc"}, "check": True},
         ["prepare", "--set", "contact.friction=abc", "--check"]),
        ("prepare", {"case": {"no.such_key": 1}, "check": True},
         ["prepare", "--set", "no.such_key=1", "--check"]),
        ("triaxial", {"specimen": str(work / "nothing"), "out": str(work / "bad")},
         ["triaxial", "--specimen", str(work / "nothing"), "--out", str(work / "bad")]),
        ("prepare", {"case": {"specimen.particles": 300}},
         ["prepare", "--set", "specimen.particles=300"]),  # no --out
    ]
    for command, kwargs, argv in cases:
        expected = cli(*argv, check=False)
        assert expected.returncode == 2 or "is required" in expected.stderr, expected.stderr
        message = expected.stderr.strip().splitlines()[0].removeprefix("dempnm: error: ")
        with pytest.raises(dempnm.Error) as e:
            dempnm.run(command, **kwargs)
        assert isinstance(e.value, dempnm.InputError) and isinstance(e.value, RuntimeError)
        assert str(e.value) == message
    with pytest.raises(dempnm.InputError, match="unknown command 'nope'"):
        dempnm.defaults("nope")
    assert not (work / "bad").exists()


def test_a_failing_progress_callable_stops_the_run(work):
    def fail(stage, fraction, figures, done):
        raise ValueError("from the callable")

    with pytest.raises(ValueError, match="from the callable"):
        dempnm.run("prepare", case=PREPARE, out=work / "stopped", threads=1, quiet=True,
                   progress=fail)
    assert not (work / "stopped" / "summary.json").exists()


def test_load(specimens):
    r = dempnm.load(specimens["py"])
    assert r.summary == specimens["summary"]
    assert {"packing", "curves/preparation"} <= set(r.tables)
    packing = r["packing"]
    assert all(isinstance(c, np.ndarray) and len(c) == 300 for c in packing.values())
    prep = r.tables["curves/preparation"]
    assert prep["step"].dtype == np.float64 and prep["void_ratio"].dtype == np.float64
    assert np.all(np.diff(prep["step"]) >= 0) and np.all(prep["step"] == np.round(prep["step"]))
    assert prep["stage"].dtype.kind == "U"
    assert prep["void_ratio"][-1] == pytest.approx(r.summary["void_ratio"], rel=1e-6)
    with pytest.raises(FileNotFoundError):
        dempnm.load(specimens["py"] / "nothing")


def test_ctrl_c_stops_a_triaxial_test_resumably(specimens, work):
    spec = str(specimens["cli"])
    straight = work / "tx_cli"
    sets = [a for k, v in TRIAXIAL.items() for a in ("--set", f"{k}={v!r}")]
    cli("triaxial", *sets, "--specimen", spec, "--out", str(straight), "--threads", "1", "--quiet")

    out = work / "tx_py"
    sent = []

    def interrupt(stage, fraction, figures, done):
        # At the shear's first progress report (its first output row): the run stops after that
        # chunk, whatever the machine's speed.
        if stage == "shear" and not done and not sent:
            sent.append(fraction)
            os.kill(os.getpid(), signal.SIGINT)

    # Python's own Ctrl-C handling for the test (a shell starts a background job with SIGINT
    # ignored, and the module leaves an ignored SIGINT ignored).
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt, match="stopped by signal 2; rerun the same command"):
            dempnm.run("triaxial", case=TRIAXIAL, specimen=spec, out=out, threads=1, quiet=True,
                       progress=interrupt)
        # Python's handler is back after the run.
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, before)
    assert sent and (out / "triaxial.checkpoint").is_file()
    assert not (out / "summary.json").exists()

    summary = dempnm.run("triaxial", case=TRIAXIAL, specimen=spec, out=out, threads=1, quiet=True)
    with open(straight / "summary.json") as f:
        expected = json.load(f)
    assert summary["resumed_from_step"] is not None
    assert summary["resumed_from_step"] > summary["shear_start_step"]
    assert read(out / "triaxial.csv") == read(straight / "triaxial.csv")
    for key in ["peak", "critical", "consolidation", "steps"]:
        assert untimed(summary[key]) == untimed(expected[key]), key
