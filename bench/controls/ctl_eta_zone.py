#!/usr/bin/python3
"""Where eta's minimum at u = 1000 comes from: S2 (top 30% of the dynamic
shear max(|s12|, |s21|) among the particles with a stress) split into the
particles the response has reached (faster than u_th at this frame or an
earlier one: analysis.h5 response_tau) and the rest, at the frame of the
minimum (S2 >= 10% of its pre-impact count). For each part: its share of
S2, its eta, and the chain share chance gives at the same pre-impact
distances from the impact point (bins of one l0, as the analysis's chance
levels).
Usage: ctl_eta_zone.py RECORD ANALYSIS_DIR (ANALYSIS_DIR from rubble analyze
RECORD -o ANALYSIS_DIR)."""
import csv, sys
import h5py
import numpy as np

from eta_common import top


def chance(members, chain, has, dist, l0):
    """Expected chain share of `members` if the chain labels were shuffled
    among the particles of the same distance bin that have a stress."""
    b = (dist / l0).astype(int)
    share = {k: chain[has & (b == k)].mean() for k in np.unique(b[members])}
    return np.mean([share[k] for k in b[members]])


def main(record, adir):
    rows = list(csv.DictReader(open(adir + "/propagation.csv")))
    n0 = int(rows[0]["eta_count"])
    keep = [r for r in rows[1:] if int(r["eta_count"]) >= 0.1 * n0]
    k = int(min(keep, key=lambda r: float(r["eta"]))["frame"])
    with h5py.File(adir + "/analysis.h5", "r") as a:
        first = a["analysis/propagation/response_tau"][()]
        chain = a["analysis/structure/chain"][()].astype(bool)
    with h5py.File(record, "r") as f:
        l0 = f.attrs["units.l0"]
        t0 = f.attrs["units.t0"]
        s0, sk = f["frames/stress"][0], f["frames/stress"][k]
        tau = (f["frames/time"][k] - f.attrs["extra.impact.time"]) / t0
        x0, y0 = f["frames/x"][0], f["frames/y"][0]
        hit = int(f.attrs["extra.impact.target"])
        v0 = f.attrs["units.v0"]
        umax = np.max(np.hypot(f["frames/vx"][1:k + 1], f["frames/vy"][1:k + 1]), axis=0) / v0
    dist = np.hypot(x0 - x0[hit], y0 - y0[hit])
    shear = np.where(np.isfinite(sk[:, 1]), np.maximum(abs(sk[:, 1]), abs(sk[:, 2])), np.nan)
    s2 = top(shear, 0.3)
    reached = first <= tau + 1e-12
    print("%s: frame %d (tau %.2e), |S2| %d, eta %.3f" % (record, k, tau, s2.sum(),
                                                         (s2 & chain).sum() / s2.sum()))
    has = np.isfinite(s0[:, 1])
    u_imp = float(rows[0].get("u_impact", 0) or 0)
    parts = [("reached", reached), ("not reached", ~reached)]
    # The not reached, by the largest speed they have had so far (u, v0 units).
    for lo, hi in ((1, np.inf), (0.1, 1), (0.01, 0.1), (0, 0.01)):
        parts.append(("  u max %g-%g" % (lo, hi), ~reached & (umax >= lo) & (umax < hi)))
    for name, part in parts:
        m = s2 & part
        if m.sum() == 0:
            continue
        print("  %-16s %4d of S2 (%.0f%%): eta %.3f, chance at the same distances %.3f" %
              (name, m.sum(), 100 * m.sum() / s2.sum(), (m & chain).sum() / m.sum(),
               chance(m, chain, has, dist, l0)))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
