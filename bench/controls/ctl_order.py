#!/usr/bin/env python3
"""Control for the b > c > a > d ordering: more particles II and more surface
particles I per realization. Each run: rubble run (no render), rubble analyze,
rise slope D(2e-3)/2e-3 and plateau mean D over tau 3e-3..4e-3 (as reproduce).
Resumable: results appended to out/ctl/order.jsonl."""
import csv, json, os, subprocess, sys

from order_common import AGGS, D_at, EXE, POINTS, ROOT

OUT = os.path.join(ROOT, "out/ctl/order")
RES = os.path.join(ROOT, "out/ctl/order.jsonl")
POLARS = {"p0": 90, "p1": 0, "p2": 180, "p3": 270}
CASES = {"a": "bidisp_u1", "b": "interior_b", "c": "interior_c", "d": "interior_d"}


def done_keys():
    if not os.path.exists(RES):
        return set()
    return {json.loads(l)["key"] for l in open(RES) if l.strip()}


def main():
    done = done_keys()
    which = sys.argv[1:] or list(AGGS)
    for r in which:
        for p in POINTS:
            for c, scen in CASES.items():
                key = "%s/%s/%s" % (r, p, c)
                if key in done:
                    continue
                d = os.path.join(OUT, r, p, c)
                sets = ["particles.aggregate=\"%s\"" % AGGS[r], "effects.gravity_every=1"]
                if c == "a":
                    sets.append("impact.polar_angle_deg=%d" % POLARS[p])
                else:
                    sets.append("impact.point=%s" % POINTS[p])
                cmd = ["nice", "-n", "5", EXE, "run", ROOT + "/scenarios/paper/%s.toml" % scen,
                       "-o", d, "--force", "--no-render", "--threads", "1"]
                for s in sets:
                    cmd += ["--set", s]
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                js = subprocess.run(["nice", "-n", "5", EXE, "analyze", d + "/record.h5", "--json",
                                     "-o", d + "/analysis"], check=True, capture_output=True,
                                    text=True).stdout
                a = json.loads(js)
                rows = [(float(x["tau"]), float(x["D"])) for x in
                        csv.DictReader(open(d + "/analysis/propagation.csv"))]
                plat = [D for t, D in rows if 3e-3 <= t <= 4e-3]
                rec = {"key": key, "real": r, "pos": p, "case": c,
                       "target": a.get("impact_particle"),
                       "slope1": D_at(rows, 1e-3) / 1e-3, "slope2": D_at(rows, 2e-3) / 2e-3,
                       "slope3": D_at(rows, 3e-3) / 3e-3,
                       "plateau": sum(plat) / len(plat) if plat else None}
                with open(RES, "a") as f:
                    f.write(json.dumps(rec) + "\n")
                # keep disk use small: the records are not needed afterwards
                os.remove(d + "/record.h5")
                print(key, rec["slope2"], flush=True)


if __name__ == "__main__":
    main()
