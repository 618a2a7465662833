"""Aggregates, checkpoints, records, running a scenario, `rubble analyze`
and rendering, from Python."""
import json
import math
import os
import subprocess

import h5py
import numpy as np
import pytest

import rubble


def test_load_aggregate_reproduces_stored_hash(aggregate_500):
    w = rubble.load_aggregate(aggregate_500)
    assert len(w) == 500
    with h5py.File(aggregate_500, "r") as f:
        assert w.state_hash() == int(f["checkpoint"].attrs["state_hash"])
        np.testing.assert_array_equal(w.x, f["checkpoint/x"][:])


def test_checkpoint_round_trip(tmp_path, aggregate_500):
    w = rubble.load_aggregate(aggregate_500)
    w.set_velocity(0, 0.05, 0.0)
    w.step(20)
    p = str(tmp_path / "c.h5")
    rubble.save_checkpoint(w, p)
    with pytest.raises(rubble.Error, match="exists"):
        rubble.save_checkpoint(w, p)
    w2 = rubble.load_checkpoint(p)
    assert w2.state_hash() == w.state_hash()
    w.step(10)
    w2.step(10)
    assert w2.state_hash() == w.state_hash()


def test_missing_file_is_a_rubble_error(tmp_path):
    with pytest.raises(rubble.Error, match="nothing.h5"):
        rubble.load_checkpoint(str(tmp_path / "nothing.h5"))
    with pytest.raises(rubble.Error, match="nothing.h5"):
        rubble.Record(str(tmp_path / "nothing.h5"))


def test_run_reports_progress(recorded):
    result, calls = recorded
    assert os.path.exists(result["record"]) and os.path.exists(result["xmf"])
    assert calls, "no progress reported"
    steps = [c[0] for c in calls]
    assert steps == sorted(steps)
    assert calls[-1][0] == calls[-1][1] == result["steps"]


def test_progress_exception_stops_the_run(tmp_path, scenario_file):
    def stop(step, total, t):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        rubble.run_scenario(scenario_file, str(tmp_path / "stopped"), progress=stop)
    assert not os.path.exists(tmp_path / "stopped" / "record.h5")


def test_record_frames_match_h5py(recorded):
    result, _ = recorded
    rec = rubble.Record(result["record"])
    with h5py.File(result["record"], "r") as f:
        n = int(f["frames_flushed"][0])
        assert len(rec) == n
        np.testing.assert_array_equal(rec.times(), f["frames/time"][:n])
        for k in (0, n - 1):
            fr = rec.frame(k)
            for name in ("x", "y", "vx", "vy", "omega", "fx", "torque"):
                np.testing.assert_array_equal(fr[name], f["frames/" + name][k])
            np.testing.assert_array_equal(fr["stress"], f["frames/stress"][k])
            o, c = f["frames/contact_offset"][k], f["frames/contact_count"][k]
            stored = f["frames/contacts"][o:o + c]
            assert len(fr["contacts"]) == c
            for field in ("i", "j", "fn", "ft", "delta_s", "flags"):
                np.testing.assert_array_equal(fr["contacts"][field], stored[field])
    assert rec.frame(-1)["step"] == rec.steps()[-1]
    assert rec.statics["radius"].shape == (500,)
    assert rec.meta["scenario_name"] == "pytest_strike"
    assert rec.meta["units"]["t0"] > 0
    assert rec.fields == {"contacts": True, "stress": True, "coordination": True}
    with pytest.raises(IndexError, match="out of range"):
        rec.frame(len(rec))
    with pytest.raises(IndexError):
        rec[-len(rec) - 1]
    w = rec.load_checkpoint()
    assert w.step_count == rec.steps()[-1]


def test_analyze_matches_the_command(recorded, tmp_path):
    result, _ = recorded
    record = result["record"]
    py = rubble.analyze(record)
    program = os.environ.get("RUBBLE_PROGRAM")
    if not program:
        pytest.skip("RUBBLE_PROGRAM not set (run through CTest)")
    out = tmp_path / "cli"
    text = subprocess.run([program, "analyze", record, "-o", str(out), "--json"], check=True,
                          capture_output=True, text=True).stdout
    cli = json.loads(text)
    assert set(cli) <= set(py)
    for key, value in cli.items():
        if isinstance(value, float):
            assert py[key] == value or (math.isnan(py[key]) and math.isnan(value)), key
        else:
            assert py[key] == value, key
    with h5py.File(out / "analysis.h5", "r") as f:
        for group in ("structure", "propagation"):
            for name, ds in f["analysis/" + group].items():
                np.testing.assert_array_equal(py[group][name], ds[()], err_msg=name)
    assert py["propagation"]["D"].shape == (len(rubble.Record(record)),)
    assert py["propagation"]["D_sector"].shape[1] == 8
    # Who the response reached: each frame's count of responded particles is
    # the number whose first response is at or before that frame's tau, a
    # responder stays one, and the movers other than the impacted particle
    # are among them.
    prop = py["propagation"]
    first = prop["response_tau"]
    assert first.shape == (py["particles"],)
    assert np.isnan(first[py["impact_particle"]])
    for k, tau in enumerate(prop["tau"]):
        assert prop["responded"][k] == np.count_nonzero(first <= tau), k
    assert prop["responded"][-1] > 0  # the strike reached someone: the checks above bite
    assert np.all(np.diff(prop["responded"]) >= 0)
    assert np.all(prop["moving_chain"] <= prop["responded_chain"])
    assert np.all((prop["reach"] >= 0) & (prop["reach"] <= 1))
    # eta's two readings are shares of the same S2 (eta_count particles), so
    # each is a whole number of them; ranking S1 over all N only adds
    # particles to S1 (the network's top half is inside the top half of N
    # when the particles without contacts rank last), never fewer.
    n2 = prop["eta_count"]
    assert np.all(n2 > 0)
    for eta in (prop["eta"], prop["eta_all_n"]):
        np.testing.assert_allclose(eta * n2, np.round(eta * n2), atol=1e-9)
    assert np.all(prop["eta_all_n"] >= prop["eta"])
    # The reached part of S2 is part of S2 and of the reached particles.
    assert np.all(prop["eta_reached_s1"] <= prop["eta_reached_count"])
    assert np.all(prop["eta_reached_count"] <= np.minimum(n2, prop["responded"]))


def test_analyze_keeps_files_when_asked(recorded, tmp_path):
    result, _ = recorded
    res = rubble.analyze(result["record"], out=tmp_path / "a", alpha=0.02)
    assert (tmp_path / "a" / "summary.json").exists()
    assert res["u_threshold"] == pytest.approx(0.02 * res["u_impact"])
    with pytest.raises(ValueError, match="impact_direction"):
        rubble.analyze(result["record"], impact_direction=[1.0])


def test_render_frame(recorded):
    result, _ = recorded
    img = rubble.render_frame(result["record"], -1, width=320, height=180)
    assert img.shape == (180, 320, 4) and img.dtype == np.uint8
    assert img[..., :3].max() > 0  # something is drawn
    with pytest.raises(IndexError):
        rubble.render_frame(result["record"], 10**6)
    with pytest.raises(rubble.Error, match="nolayer"):
        rubble.render_frame(result["record"], 0, layers=["nolayer"], width=64, height=64)
