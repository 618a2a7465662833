#!/usr/bin/python3
"""Control for eta's minimum at u = 1000: which area divides the dynamic
stress. The analysis divides each frame's eq. 3 moment by the particle's
area in that frame's own tessellation (docs/stress.md), so a particle that
keeps two contacts of a broken-up cell gets the area of that cell. Here the
moment M_p = sum_c f (x) r + the rotational terms is rebuilt from the
recorded contacts and divided instead by the particle's pre-impact area
(the tessellation of frame 0), as a post-processor that tessellates once
would do.

Readings, each with S1 = top 50% of pre-impact |Tr| over the network and
S2 = top 30% of max(|s12|, |s21|); minimum over the frames where the
particles with a stress are >= 10% of their first count (as the REPORT's
row):
  frame areas        the analysis (the recorded stress), as a check
  pre-impact areas   the same particles (those with a stress this frame)
  pre-impact, all    every particle with a pre-impact area, zero moment
                     when it has no contact left
The moment rebuilt from the contacts must give the recorded stress: the
script prints the largest relative difference of the frame-area reading.
Usage: ctl_eta_areas.py RECORD..."""
import sys
import h5py
import numpy as np

from eta_common import top


def moments(c, radius, inertia, omega, torque):
    """eq. 3's numerator per particle, (N, 4): xx, xy, yx, yy."""
    n = len(radius)
    m = np.zeros((n, 4))
    i, j = c["i"], c["j"]
    nx, ny = c["nx"], c["ny"]
    fx = -c["fn"] * nx - c["ft"] * ny  # force of j on i: -fn n + ft t, t = (-ny, nx)
    fy = -c["fn"] * ny + c["ft"] * nx
    for p, sign, r in ((i, 1.0, radius[i] - 0.5 * c["overlap"]),
                       (j, -1.0, radius[j] - 0.5 * c["overlap"])):
        rx, ry = sign * r * nx, sign * r * ny
        gx, gy = sign * fx, sign * fy
        np.add.at(m[:, 0], p, gx * rx)
        np.add.at(m[:, 1], p, gx * ry)
        np.add.at(m[:, 2], p, gy * rx)
        np.add.at(m[:, 3], p, gy * ry)
    spin = inertia * omega ** 2
    m[:, 0] += spin
    m[:, 3] += spin
    m[:, 1] += torque
    m[:, 2] -= torque
    return m


def shear_of(s):
    return np.maximum(np.abs(s[:, 1]), np.abs(s[:, 2]))


def main(paths):
    for path in paths:
        with h5py.File(path, "r") as f:
            radius = f["static/radius"][()]
            inertia = f["static/inertia"][()]
            stress = f["frames/stress"]
            off, cnt = f["frames/contact_offset"][()], f["frames/contact_count"][()]
            contacts = f["frames/contacts"]
            omega, torque = f["frames/omega"], f["frames/torque"]
            nf = stress.shape[0]

            def frame(k):
                c = contacts[off[k]:off[k] + cnt[k]]
                return stress[k], moments(c, radius, inertia, omega[k], torque[k]), c

            s0, m0, _ = frame(0)
            tr0 = np.abs(s0[:, 0] + s0[:, 3])
            area0 = (m0[:, 0] + m0[:, 3]) / (s0[:, 0] + s0[:, 3])
            s1 = top(tr0, 0.5)
            etas = {"frame areas": [], "pre-impact areas": [], "pre-impact, all": []}
            first = {}  # the count of particles with a stress in frame 1
            worst = 0.0
            for k in range(1, nf):
                sk, mk, _ = frame(k)
                defined = np.isfinite(sk[:, 1])
                # Check: the recorded stress is the rebuilt moment over some
                # area, the same for all four components.
                area_k = np.where(defined, (mk[:, 0] + mk[:, 3]) / np.where(
                    defined, sk[:, 0] + sk[:, 3], 1), np.nan)
                ok = defined & (np.abs(sk[:, 0] + sk[:, 3]) > 0)
                if ok.any():
                    rel = np.abs(mk[ok, 1] / area_k[ok] - sk[ok, 1]) / (
                        np.abs(sk[ok]).max(axis=1) + 1e-300)
                    worst = max(worst, float(rel.max()))
                readings = {
                    "frame areas": np.where(defined, shear_of(sk), np.nan),
                    "pre-impact areas": np.where(defined, shear_of(mk) / area0, np.nan),
                    "pre-impact, all": shear_of(mk) / area0,  # NaN where no pre-impact area
                }
                n = defined.sum()
                first.setdefault("n", n)
                if n < 0.1 * first["n"]:
                    continue
                for name, v in readings.items():
                    s2 = top(v, 0.3)
                    etas[name].append((k, (s1 & s2).sum() / s2.sum()))
            print(path)
            print("  rebuilt moment / frame area vs recorded stress: max rel. diff %.1e" % worst)
            for name, e in etas.items():
                kmin, emin = min(e, key=lambda t: t[1])
                print("  %-17s eta minimum %.3f (frame %d of %d)" % (name, emin, kmin, nf - 1))


if __name__ == "__main__":
    main(sys.argv[1:])
