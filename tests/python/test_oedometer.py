"""`dempnm.run("oedometer", ...)` against the CLI: the same oedometer.csv bit for bit and the
same summary (wall times aside) from one prepared specimen; load() reads the curve back; a bad key
raises dempnm.InputError with the CLI's message.

Run by ctest with the other Python tests (tests/CMakeLists.txt)."""

import os
import subprocess

import pytest

import dempnm

EXE = os.environ.get("DEMPNM_EXECUTABLE") or dempnm._dempnm.executable
PREPARE = {"specimen.particles": 300, "specimen.seed": 3, "compression.target_void_ratio": 0.0}
OEDOMETER = {"oedometer.vertical_stress_target": 1e6}


def untimed(d):
    if isinstance(d, dict):
        return {k: untimed(v) for k, v in d.items() if "seconds" not in k}
    return d


def test_oedometer_python_equals_cli(tmp_path):
    spec = tmp_path / "spec"
    dempnm.run("prepare", case=PREPARE, out=spec, threads=1, quiet=True)
    assert "oedometer" in dempnm.commands()
    assert dempnm.defaults("oedometer")["oedometer.seating_stress"] == 10e3
    py = dempnm.run("oedometer", case=OEDOMETER, out=tmp_path / "py", specimen=spec, threads=1,
                    quiet=True)
    sets = [a for k, v in OEDOMETER.items() for a in ("--set", f"{k}={v!r}")]
    subprocess.run([EXE, "oedometer", *sets, "--specimen", str(spec), "--out",
                    str(tmp_path / "cli"), "--threads", "1", "--quiet"], check=True,
                   capture_output=True)
    with open(tmp_path / "py" / "oedometer.csv", "rb") as a, \
            open(tmp_path / "cli" / "oedometer.csv", "rb") as b:
        assert a.read() == b.read()
    r = dempnm.load(tmp_path / "cli")
    assert untimed(py) == untimed(r.summary)
    k0 = r.tables["oedometer"]["k0"]
    assert abs(k0[0] - 1) < 0.05 and k0[-1] < 0.9, k0
    with pytest.raises(dempnm.InputError, match="oedometer.seating_stress"):
        dempnm.run("oedometer", case={"oedometer.seating_stress": -1.0}, out=tmp_path / "bad",
                   specimen=spec)
    assert not (tmp_path / "bad").exists()
