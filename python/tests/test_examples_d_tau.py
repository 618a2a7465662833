"""The examples' D(tau) are `rubble analyze`'s: examples/d_tau_cases.py and
examples/strike.py give, for a record, the numbers of `rubble analyze
--json` and its analysis.h5 (the same definition, frames and reference
state; strike.py once recomputed D from live views, for another particle,
dt and sampling than the scenario it was compared with)."""
import json
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from conftest import SOURCE

PROGRAM = os.environ.get("RUBBLE_PROGRAM")
pytestmark = pytest.mark.skipif(not PROGRAM, reason="RUBBLE_PROGRAM not set (run through CTest)")
ENV = dict(os.environ, MPLBACKEND="Agg")


def cli_analyze(record, out):
    r = subprocess.run([PROGRAM, "analyze", str(record), "--json", "-o", str(out)],
                       capture_output=True, text=True, check=True)
    js = json.loads(r.stdout.strip().splitlines()[-1])
    g = h5py.File(out / "analysis.h5", "r")["analysis/propagation"]
    return js, {k: g[k][()] for k in ("tau", "D", "D_sector")}


def test_d_tau_cases_equals_rubble_analyze(recorded, tmp_path):
    result, _ = recorded
    script = SOURCE / "examples" / "d_tau_cases.py"
    assert len(script.read_text().splitlines()) <= 20
    subprocess.run([sys.executable, str(script), result["record"]], cwd=tmp_path, env=ENV,
                   check=True, capture_output=True)
    case = os.path.basename(os.path.dirname(result["record"]))
    csv = np.loadtxt(tmp_path / "out" / "d_tau" / f"{case}.csv", delimiter=",", skiprows=1)
    js, a = cli_analyze(result["record"], tmp_path / "cli")
    np.testing.assert_array_equal(csv[:, 0], a["tau"])
    np.testing.assert_array_equal(csv[:, 1], a["D"])
    np.testing.assert_array_equal(csv[:, 2:], a["D_sector"])
    assert csv[-1, 1] == pytest.approx(js["D_final"], rel=1e-9)  # JSON prints 10 digits
    assert csv[-1, 1] > 0


def test_strike_example_equals_rubble_analyze(tmp_path):
    out = tmp_path / "strike"
    subprocess.run([sys.executable, str(SOURCE / "examples" / "strike.py"), "-o", str(out),
                    "--tau-end", "4e-4", "--aggregate",
                    str(SOURCE / "scenarios" / "aggregates" / "bidisperse_500.h5")],
                   env=ENV, check=True, capture_output=True)
    csv = np.loadtxt(out / "d_tau.csv", delimiter=",", skiprows=1)
    js, a = cli_analyze(out / "record.h5", tmp_path / "cli")
    np.testing.assert_array_equal(csv[:, 0], a["tau"])
    np.testing.assert_array_equal(csv[:, 1], a["D"])
    assert (out / "d_tau.png").stat().st_size > 0
