#!/usr/bin/python3
"""Control for the b > c > a > d order: does the sense of the kick along
the chain matter, into the aggregate or out toward its surface? Runs case b
(0 degrees to the local chain) and its reverse (180 degrees) on the four
particles II of each realization (as ctl_order.py), and prints each run's
rise slope D(2e-3)/2e-3 with the kick's radial component (+1: straight
toward the centre of mass, -1: straight out). Results: out/ctl/sense.jsonl
(resumable)."""
import csv, json, os, subprocess, sys
import h5py
import numpy as np

from order_common import AGGS, CTL, D_at, EXE, POINTS, ROOT

OUT = os.path.join(CTL, "sense")
RES = os.path.join(CTL, "sense.jsonl")
ANGLES = {"b": 0, "b_reversed": 180}


def radial(record):
    """The kick's component toward the centre of mass (pre-impact frame)."""
    with h5py.File(record, "r") as f:
        x, y, m = f["frames/x"][0], f["frames/y"][0], f["static/mass"][:]
        t = int(f.attrs["extra.impact.target"])
        kick = np.array([f.attrs["extra.impact.direction_x"], f.attrs["extra.impact.direction_y"]])
    inward = np.array([np.sum(m * x) / np.sum(m) - x[t], np.sum(m * y) / np.sum(m) - y[t]])
    return float(kick @ inward / (np.linalg.norm(kick) * np.linalg.norm(inward))), t


def main():
    done = set()
    if os.path.exists(RES):
        done = {json.loads(l)["key"] for l in open(RES) if l.strip()}
    for r in sys.argv[1:] or list(AGGS):
        for p, point in POINTS.items():
            for case, angle in ANGLES.items():
                key = "%s/%s/%s" % (r, p, case)
                if key in done:
                    continue
                d = os.path.join(OUT, r, p, case)
                cmd = [EXE, "run", ROOT + "/scenarios/paper/interior_b.toml", "-o", d, "--force",
                       "--no-render", "--threads", "1",
                       "--set", "particles.aggregate=\"%s\"" % AGGS[r],
                       "--set", "effects.gravity_every=1",
                       "--set", "impact.point=%s" % point,
                       "--set", "impact.angle_deg=%d" % angle]
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                subprocess.run([EXE, "analyze", d + "/record.h5", "--json", "-o", d + "/analysis"],
                               check=True, capture_output=True)
                rows = [(float(q["tau"]), float(q["D"])) for q in
                        csv.DictReader(open(d + "/analysis/propagation.csv"))]
                cos_in, t = radial(d + "/record.h5")
                rec = {"key": key, "real": r, "pos": p, "case": case, "target": t,
                       "radial": cos_in, "slope2": D_at(rows, 2e-3) / 2e-3}
                with open(RES, "a") as f:
                    f.write(json.dumps(rec) + "\n")
                for name in ("record.h5", "record.contacts.h5"):  # keep disk use small
                    if os.path.exists(os.path.join(d, name)):
                        os.remove(os.path.join(d, name))
                print(json.dumps(rec), flush=True)


if __name__ == "__main__":
    main()
