#!/usr/bin/env python3
"""Control for eta's minima: how much they move with the impact point. The
paper reports one surface impact; the REPORT's five realizations each strike
the d = 10 m surface particle at polar angle 90 deg. Here each realization
is struck at 0, 90, 180 and 270 deg (u = 1 and u = 1000, as the paper's
cases otherwise), and eta's minimum is read as the REPORT reads it (u = 1000:
over the frames where S2 keeps >= 10% of its pre-impact count), with S1
ranked over the network (eta) and over all N (eta_all_n).
Resumable: results appended to out/ctl/eta_points.jsonl; then prints the
spread per case and the share of impact points at or above the paper's
bound. Usage: ctl_eta_points.py [r1 r2 ...]"""
import csv, json, math, os, subprocess, sys

from order_common import AGGS, CTL, EXE, ROOT

OUT = os.path.join(CTL, "eta_points")
RES = os.path.join(CTL, "eta_points.jsonl")
POLARS = [0, 90, 180, 270]
CASES = {"u1": ("bidisp_u1", 0.95), "u1000": ("bidisp_u1000", 0.72)}


def minima(path):
    rows = list(csv.DictReader(open(path)))
    n0 = int(rows[0]["eta_count"])
    keep = [r for r in rows[1:] if int(r["eta_count"]) >= 0.1 * n0]
    return (min(float(r["eta"]) for r in keep), min(float(r["eta_all_n"]) for r in keep))


def run(r, polar, case):
    d = os.path.join(OUT, r, "%d" % polar, case)
    cmd = ["nice", "-n", "5", EXE, "run", ROOT + "/scenarios/paper/%s.toml" % CASES[case][0], "-o",
           d, "--force", "--no-render", "--threads", "2",
           "--set", "particles.aggregate=\"%s\"" % AGGS[r], "--set", "effects.gravity_every=1",
           "--set", "impact.polar_angle_deg=%d" % polar]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    subprocess.run(["nice", "-n", "5", EXE, "analyze", d + "/record.h5", "-o", d + "/analysis"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    eta, eta_all_n = minima(d + "/analysis/propagation.csv")
    os.remove(d + "/record.h5")  # keep disk use small
    return eta, eta_all_n


def summary():
    recs = [json.loads(l) for l in open(RES) if l.strip()]
    for case, (_, bound) in CASES.items():
        for key in ("eta", "eta_all_n"):
            v = [x[key] for x in recs if x["case"] == case]
            if len(v) < 2:
                continue
            m = sum(v) / len(v)
            sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
            print("%-5s %-9s n=%2d mean %.3f sd %.3f range [%.3f, %.3f]  >= %.2f: %d of %d" %
                  (case, key, len(v), m, sd, min(v), max(v), bound, sum(x >= bound for x in v),
                   len(v)))
        # Between realizations against within one (the impact point).
        by_r = {}
        for x in recs:
            if x["case"] == case:
                by_r.setdefault(x["real"], []).append(x["eta"])
        print("%-5s eta per realization (0, 90, 180, 270 deg): %s" %
              (case, "; ".join("%s %s" % (r, " ".join("%.3f" % e for e in v))
                               for r, v in sorted(by_r.items()))))


def main():
    os.makedirs(CTL, exist_ok=True)
    done = set()
    if os.path.exists(RES):
        done = {json.loads(l)["key"] for l in open(RES) if l.strip()}
    for r in sys.argv[1:] or list(AGGS):
        for polar in POLARS:
            for case in CASES:
                key = "%s/%d/%s" % (r, polar, case)
                if key in done:
                    continue
                eta, eta_all_n = run(r, polar, case)
                with open(RES, "a") as f:
                    f.write(json.dumps({"key": key, "real": r, "polar": polar, "case": case,
                                        "eta": eta, "eta_all_n": eta_all_n}) + "\n")
                print(key, "%.3f %.3f" % (eta, eta_all_n), flush=True)
    summary()


if __name__ == "__main__":
    main()
