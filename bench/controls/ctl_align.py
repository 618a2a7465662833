#!/usr/bin/python3
"""Control for case a's rise: is a surface particle I fast when its kick
(toward the centre of mass) is aligned with the chains around it? Reads the
order control's results (out/ctl/order.jsonl and each run's
analysis/structure.csv, from ctl_order.py) and prints, per particle I, the
alignment |cos| of the kick with the principal compressive axes of the
chain particles within 15 m and 30 m (weighted by |Tr|; 2/pi for random
axes) and its rise slope, then the correlations."""
import csv, json, os
import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
CTL = os.path.join(ROOT, "out", "ctl")


def alignment(structure, target, radius):
    rows = list(csv.DictReader(open(structure)))
    x = np.array([float(r["x_m"]) for r in rows])
    y = np.array([float(r["y_m"]) for r in rows])
    s = np.array([[float(r[k]) for k in ("sxx", "sxy", "syx", "syy")] for r in rows])
    chain = np.array([int(r["chain"]) for r in rows])
    trace = np.abs(s[:, 0] + s[:, 3])
    kick = np.array([x.mean() - x[target], y.mean() - y[target]])
    kick /= np.linalg.norm(kick)
    near = (np.hypot(x - x[target], y - y[target]) < radius) & (chain == 1) & np.isfinite(trace)
    near[target] = False
    cosines, weights = [], []
    for p in np.where(near)[0]:
        sym = 0.5 * (s[p, 1] + s[p, 2])
        _, vectors = np.linalg.eigh(np.array([[s[p, 0], sym], [sym, s[p, 3]]]))
        cosines.append(abs(vectors[:, 0] @ kick))  # the most compressive axis
        weights.append(trace[p])
    return (np.average(cosines, weights=weights) if cosines else np.nan), len(cosines)


def main():
    runs = [json.loads(l) for l in open(os.path.join(CTL, "order.jsonl")) if l.strip()]
    table = []
    for r in runs:
        if r["case"] != "a":
            continue
        structure = os.path.join(CTL, "order", r["key"], "analysis", "structure.csv")
        a15, n15 = alignment(structure, r["target"], 15.0)
        a30, n30 = alignment(structure, r["target"], 30.0)
        table.append((a15, a30, r["slope2"]))
        print("%s align15 %.2f (%d) align30 %.2f (%d) rise slope %.0f"
              % (r["key"], a15, n15, a30, n30, r["slope2"]))
    t = np.array(table)
    for col, name in ((0, "15 m"), (1, "30 m")):
        ok = np.isfinite(t[:, col])
        print("%s: %d samples, correlation with the rise slope %.2f"
              % (name, ok.sum(), np.corrcoef(t[ok, col], t[ok, 2])[0, 1]))


if __name__ == "__main__":
    main()
