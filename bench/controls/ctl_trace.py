#!/usr/bin/env python3
"""Control for median/max |Tr(sigma0)|: is the ratio what the exponential tail
above the median predicts for the maximum of that many particles, and how do
the area rule and the boundary layer move it? Per aggregate: rubble analyze
(structure.csv, quadrons.csv), then
  - predicted max = median + tail_scale * H(n_above) (H: harmonic number, the
    expected maximum of n_above exponential samples above the median);
  - the signed rule: A_p = sum A_q (Tr scaled by A_rule / A_signed, particles
    with A_signed <= 0 left out);
  - bulk only: particles without an edge on the outer boundary."""
import csv, json, math, os, subprocess, sys
from collections import defaultdict

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, "build/rubble")


def median(v):
    v = sorted(v)
    n = len(v)
    return 0.5 * (v[(n - 1) // 2] + v[n // 2])


def one(h5, out):
    if not os.path.exists(out + "/summary.json"):
        subprocess.run(["nice", "-n", "5", EXE, "analyze", h5, "-o", out, "--json"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    js = json.load(open(out + "/summary.json"))
    S = list(csv.DictReader(open(out + "/structure.csv")))
    signed = defaultdict(float)
    for q in csv.DictReader(open(out + "/quadrons.csv")):
        signed[int(q["particle"])] += float(q["area_m2"])
    tr = [abs(float(s["trace"])) for s in S if s["trace"] not in ("nan", "")]
    m, mx = median(tr), max(tr)
    above = [t for t in tr if t > m]
    scale = sum(t - m for t in above) / len(above)
    H = sum(1.0 / k for k in range(1, len(above) + 1))
    pred = m + scale * H
    sg = []
    for s in S:
        if s["trace"] in ("nan", ""):
            continue
        a, b = float(s["area_m2"]), signed[int(s["id"])]
        if b > 0:
            sg.append(abs(float(s["trace"])) * a / b)
    bulk = [abs(float(s["trace"])) for s in S
            if s["trace"] not in ("nan", "") and s["boundary"] == "0"]
    top = sorted(tr)[-5:]
    imax = max((s for s in S if s["trace"] not in ("nan", "")), key=lambda s: abs(float(s["trace"])))
    return {"median": m, "max": mx, "ratio": m / mx, "n_above": len(above),
            "tail_scale": scale, "scale_over_median": scale / m,
            "predicted_max": pred, "predicted_ratio": m / pred,
            "scale_over_median_for_0.054": (1 / 0.054 - 1) / H,
            "p_gt_100": sum(t > 100 for t in tr) / len(tr),
            "p_gt_100_from_tail": 0.5 * math.exp(-(100 - m) / scale),
            "signed_ratio": median(sg) / max(sg), "signed_max": max(sg),
            "signed_left_out": len(tr) - len(sg),
            "bulk_ratio": median(bulk) / max(bulk), "bulk_max": max(bulk),
            "top5": top, "max_particle_boundary": imax["boundary"],
            "max_particle_coordination": imax["coordination"],
            "max_particle_radius": imax["radius_m"],
            "max_particle_r_from_com": None,
            "z_bulk": js.get("coordination_bulk")}


def main():
    aggs = {"r1": ROOT + "/scenarios/aggregates/bidisperse_3000.h5"}
    for k, s in enumerate([3001, 3002, 3003, 3004], start=2):
        aggs["r%d" % k] = ROOT + "/out/reproduce/realizations/bidisperse_3000_seed%d.h5" % s
    for a in sys.argv[1:]:
        aggs[os.path.basename(a)] = a
    for k, h5 in aggs.items():
        print(k, json.dumps(one(h5, ROOT + "/out/ctl/trace/" + k)), flush=True)


if __name__ == "__main__":
    main()
