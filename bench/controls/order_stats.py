#!/usr/bin/env python3
"""Statistics of out/ctl/order.jsonl: per measure, the pairwise differences
b-c, c-a, a-d (and b-d, c-d) over all (realization, position) samples, mean
and 95% t interval; and how much of the spread is the struck particle."""
import json, math, os, statistics as st
from collections import defaultdict

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
        9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131,
        16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093, 20: 2.086}


def ci(v):
    m = st.mean(v)
    if len(v) < 2:
        return m, float("nan"), float("nan")
    h = T975.get(len(v) - 1, 2.0) * st.stdev(v) / math.sqrt(len(v))
    return m, m - h, m + h


R = [json.loads(l) for l in open(os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "out/ctl/order.jsonl"))]
t = defaultdict(dict)
for r in R:
    t[(r["real"], r["pos"])][r["case"]] = r
full = {k: v for k, v in t.items() if len(v) == 4}
print("samples (realization x position):", len(full))
for meas in ("slope1", "slope2", "slope3", "plateau"):
    print("==", meas)
    for c in "abcd":
        v = [x[c][meas] for x in full.values()]
        m, lo, hi = ci(v)
        print("  %s mean %.4g [%.4g, %.4g] sd %.3g" % (c, m, lo, hi, st.stdev(v)))
    for hi_, lo_ in (("b", "c"), ("c", "a"), ("a", "d"), ("c", "d"), ("b", "d"), ("b", "a")):
        v = [x[hi_][meas] - x[lo_][meas] for x in full.values()]
        m, lo, hi = ci(v)
        pos = sum(1 for d in v if d > 0)
        print("  %s-%s mean %.4g [%.4g, %.4g]  >0 in %d/%d" % (hi_, lo_, m, lo, hi, pos, len(v)))
    # spread of one direction between particles II of the same realization,
    # against the spread between realizations of the p0 particle
    within = []
    for c in "bcd":
        per = defaultdict(list)
        for (r, p), x in full.items():
            per[r].append(x[c][meas])
        within += [st.stdev(v) for v in per.values() if len(v) > 1]
    print("  sd of b/c/d between particles II of one realization: %.3g" % st.mean(within))
    # ordering counts per sample
    orders = defaultdict(int)
    for x in full.values():
        orders[" > ".join(sorted("abcd", key=lambda c: -x[c][meas]))] += 1
    print("  orderings:", dict(sorted(orders.items(), key=lambda kv: -kv[1])[:6]))
