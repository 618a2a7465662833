"""`rubble export --format h5md`: the file passes tests/h5md_check.py (a
checker written from the H5MD 1.1 specification) with values equal to the
record's; the checker itself catches violations; existing files and the
record itself are never overwritten by mistake."""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from conftest import SOURCE

PROGRAM = os.environ.get("RUBBLE_PROGRAM")
pytestmark = pytest.mark.skipif(not PROGRAM, reason="RUBBLE_PROGRAM not set (run through CTest)")
CHECKER = SOURCE / "tests" / "h5md_check.py"


def export(record, out, *extra):
    return subprocess.run([PROGRAM, "export", record, "--format", "h5md", "-o", str(out), *extra],
                          capture_output=True, text=True)


def check(path, *extra):
    return subprocess.run([sys.executable, str(CHECKER), str(path), *extra],
                          capture_output=True, text=True)


@pytest.fixture(scope="module")
def exported(recorded, tmp_path_factory):
    result, _ = recorded
    out = tmp_path_factory.mktemp("h5md") / "run.h5md"
    r = export(result["record"], out, "--author", "A. Tester")
    assert r.returncode == 0, r.stderr
    return result["record"], out


def test_conforms_and_equals_the_record(exported):
    record, out = exported
    r = check(out, "--record", record)
    assert r.returncode == 0, r.stdout
    assert "conformant, values equal" in r.stdout
    f = h5py.File(out, "r")
    assert f["h5md/author"].attrs["name"] == b"A. Tester"
    assert f["particles/all/position/value"].shape[1:] == (500, 2)
    # Every element shares position's step and time (hard links, one object).
    assert f["particles/all/velocity/step"].id == f["particles/all/position/step"].id
    assert f["particles/all/box/edges/time"].id == f["particles/all/position/time"].id
    assert f[f["connectivity/contacts"].attrs["particles_group"]].name == "/particles/all"


def test_every_kth_frame(recorded, tmp_path):
    result, _ = recorded
    out = tmp_path / "every.h5md"
    assert export(result["record"], out, "--every", "3").returncode == 0
    frames = h5py.File(result["record"], "r")["frames/step"].shape[0]
    assert h5py.File(out, "r")["particles/all/position/value"].shape[0] == (frames + 2) // 3
    assert check(out, "--record", result["record"], "--every", "3").returncode == 0
    # The wrong cadence does not pass as equal.
    r = check(out, "--record", result["record"], "--every", "2")
    assert r.returncode == 1 and "differs from the record" in r.stdout


def broken(src, tmp_path, edit):
    dst = tmp_path / "broken.h5md"
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        edit(f)
    return check(dst)


@pytest.mark.parametrize("edit, message", [
    (lambda f: f["h5md"].attrs.__delitem__("version"), "missing attribute version"),
    (lambda f: f["h5md"].attrs.__setitem__("version", np.array([2, 0], np.int32)),
     "this checker knows H5MD 1.1"),
    (lambda f: f["particles/all/box"].attrs.__delitem__("dimension"),
     "missing attribute dimension"),
    (lambda f: f["particles/all/box"].attrs.__setitem__(
        "boundary", np.array([b"open", b"none"], "S5")), "must be periodic or none"),
    (lambda f: f["h5md/creator"].attrs.__setitem__("name", "rubble"),  # variable length
     "must be a fixed-length string"),
    (lambda f: f["particles/all/position/value"].attrs.__setitem__("unit", "meters"),
     "is not a unit factor"),
    (lambda f: f["particles/all/mass"].attrs.__setitem__("unit", "kg kg"), "occurs twice"),
    (lambda f: (f["particles/all/velocity"].__delitem__("step"),
                f["particles/all/velocity"].create_dataset("step", data=[3, 2, 1] * 5)),
     "increase monotonically"),
    (lambda f: (f["particles/all/box/edges"].__delitem__("time"),
                f["particles/all/box/edges"].create_dataset(
                    "time", data=f["particles/all/position/time"][()])),
     "hard links to position's"),
    (lambda f: f["connectivity/contacts"].attrs.__delitem__("particles_group"),
     "particles_group"),
    (lambda f: f.__delitem__("h5md"), "missing the mandatory group h5md"),
])
def test_the_checker_catches(exported, tmp_path, edit, message):
    _, out = exported
    r = broken(out, tmp_path, edit)
    assert r.returncode == 1 and message in r.stdout, r.stdout


def test_refuses_existing_files_and_the_record(recorded, tmp_path):
    result, _ = recorded
    out = tmp_path / "keep.h5md"
    out.write_bytes(b"precious")
    r = export(result["record"], out)
    assert r.returncode != 0 and "exists (use --force" in r.stderr
    assert out.read_bytes() == b"precious"
    assert not (tmp_path / "keep.h5md.partial").exists()
    assert export(result["record"], out, "--force").returncode == 0
    assert check(out).returncode == 0
    # Not even --force writes over the record being read.
    before = open(result["record"], "rb").read()
    r = export(result["record"], result["record"], "--force")
    assert r.returncode != 0 and "is the record being exported" in r.stderr
    assert open(result["record"], "rb").read() == before
