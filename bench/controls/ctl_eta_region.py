#!/usr/bin/python3
"""Control for eta's minimum at u = 1000: is it the aggregate's outer layer
or the blasted zone around the impact? eta (S1 = top 50% of pre-impact |Tr|,
S2 = top 30% of max(|s12|, |s21|)) over all particles, over the bulk only
(the analysis's boundary flag off), and beyond 3 l0 of the impact point;
minimum over the frames where S2 keeps >= 10% of its first count.
With WINDOW > 1, S2 comes from each particle's shear averaged over WINDOW
frames centred on the frame (the sampling of the shear in time).
Usage: ctl_eta_region.py RECORD STRUCTURE_CSV [WINDOW] (STRUCTURE_CSV from
rubble analyze RECORD)."""
import csv, sys, warnings
import h5py
import numpy as np

from eta_common import top


def main(record, structure, window=1):
    boundary = np.array([int(r["boundary"]) for r in csv.DictReader(open(structure))], bool)
    with h5py.File(record, "r") as f:
        l0 = f.attrs["units.l0"]
        stress = f["frames/stress"][()]
        x0, y0 = f["frames/x"][0], f["frames/y"][0]
        hit = int(f.attrs["extra.impact.target"])
        dist = np.hypot(x0 - x0[hit], y0 - y0[hit])
        trace0 = np.abs(stress[0][:, 0] + stress[0][:, 3])
        shear = np.maximum(abs(stress[:, :, 1]), abs(stress[:, :, 2]))
        defined = np.isfinite(stress[:, :, 1]) & (np.abs(stress).sum(2) > 0)
        shear = np.where(defined, shear, np.nan)
        for name, keep in (("all", np.ones(len(trace0), bool)), ("bulk only", ~boundary),
                           ("beyond 3 l0 of the impact", dist > 3 * l0)):
            s1 = top(np.where(keep, trace0, np.nan), 0.5)
            etas, first = [], None
            for k in range(1, stress.shape[0]):
                valid = defined[k] & keep
                first = valid.sum() if first is None else first
                if valid.sum() < 0.1 * first:
                    continue
                lo, hi = max(1, k - window // 2), min(stress.shape[0], k + window // 2 + 1)
                with warnings.catch_warnings():  # all-NaN columns: no contact in the window
                    warnings.simplefilter("ignore", RuntimeWarning)
                    mean = np.nanmean(shear[lo:hi], axis=0)
                s2 = top(np.where(valid, mean, np.nan), 0.3)
                etas.append((s1 & s2).sum() / s2.sum())
            print("%-27s eta minimum %.3f" % (name, min(etas)))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 1)
