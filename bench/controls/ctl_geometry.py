#!/usr/bin/python3
"""Control for the b > c > a > d order: how much of it is the geometry of D?
D is the movers' mean distance from the impact point over R_g, and its
ceiling (every particle moving) is the mean distance from the impact point
to the whole aggregate, D_all: larger for a surface particle I than for an
interior particle II. Reads the order control (out/ctl/order.jsonl and each
run's analysis/, from ctl_order.py) and prints D_all per case and the
pairwise differences of the rise slope D(2e-3)/2e-3, raw and with D
divided by D_all (mean [95% interval] over the 20 samples), and the same for
the plateau, the mean D over tau 3e-3..4e-3."""
import csv, json, math, os
import numpy as np

from order_common import CTL, D_at

T975_19 = 2.093  # t(0.975, 19): 20 samples


def sample(key, target):
    d = os.path.join(CTL, "order", key, "analysis")
    st = list(csv.DictReader(open(os.path.join(d, "structure.csv"))))
    x = np.array([float(s["x_m"]) for s in st])
    y = np.array([float(s["y_m"]) for s in st])
    m = np.array([float(s["radius_m"]) ** 2 for s in st])  # equal density: mass ~ r^2
    cx, cy = np.average(x, weights=m), np.average(y, weights=m)
    rg = math.sqrt(np.average((x - cx) ** 2 + (y - cy) ** 2, weights=m))
    d_all = np.mean(np.hypot(x - x[target], y - y[target])) / rg
    prop = [(float(q["tau"]), float(q["D"])) for q in
            csv.DictReader(open(os.path.join(d, "propagation.csv")))]
    slope = D_at(prop, 2e-3) / 2e-3
    plateau = np.mean([D for t, D in prop if 3e-3 <= t <= 4e-3])
    return slope, slope / d_all, d_all, plateau, plateau / d_all


def interval(v):
    v = np.array(v)
    h = T975_19 * v.std(ddof=1) / math.sqrt(len(v))
    return "%+.1f [%+.1f, %+.1f], %d of %d > 0" % (v.mean(), v.mean() - h, v.mean() + h,
                                                  (v > 0).sum(), len(v))


def interval3(v):
    v = np.array(v)
    h = T975_19 * v.std(ddof=1) / math.sqrt(len(v))
    return "%+.3f [%+.3f, %+.3f], %d of %d > 0" % (v.mean(), v.mean() - h, v.mean() + h,
                                                  (v > 0).sum(), len(v))


def main():
    runs = [json.loads(l) for l in open(os.path.join(CTL, "order.jsonl")) if l.strip()]
    val = {r["key"]: sample(r["key"], r["target"]) for r in runs}
    places = sorted({k.rsplit("/", 1)[0] for k in val})
    for c in "abcd":
        print("%s: D_all = %.2f R_g (mean)" % (c, np.mean([val[p + "/" + c][2] for p in places])))
    for hi, lo in (("b", "c"), ("c", "a"), ("a", "d"), ("c", "d"), ("b", "a")):
        raw = [val[p + "/" + hi][0] - val[p + "/" + lo][0] for p in places]
        norm = [val[p + "/" + hi][1] - val[p + "/" + lo][1] for p in places]
        print("%s - %s: raw %s; D / D_all %s" % (hi, lo, interval(raw), interval(norm)))
    print("plateau, mean D over tau 3e-3..4e-3:")
    for hi, lo in (("b", "c"), ("c", "a"), ("a", "d"), ("c", "d"), ("b", "a")):
        raw = [val[p + "/" + hi][3] - val[p + "/" + lo][3] for p in places]
        norm = [val[p + "/" + hi][4] - val[p + "/" + lo][4] for p in places]
        print("%s - %s: raw %s; D / D_all %s" % (hi, lo, interval3(raw), interval3(norm)))


if __name__ == "__main__":
    main()
