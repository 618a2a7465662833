#!/usr/bin/python3
"""Control for eta: which particles S1 ranks. The analysis takes the top 50%
of pre-impact |Tr| among the particles with a stress (the contact network,
rattlers with no contact left out); the paper's "top 50% of the pre-impact
compressive stress" may rank all N particles, a particle without contacts
having none. Prints, per record, |S1| and eta's minimum (frames where S2
keeps >= 10% of its first count) and its first-frame value both ways.
Usage: ctl_s1_population.py RECORD [RECORD ...]"""
import sys
import h5py
import numpy as np

from eta_common import top


def main(paths):
    for path in paths:
        with h5py.File(path, "r") as f:
            stress = f["frames/stress"][()]
        trace0 = np.abs(stress[0][:, 0] + stress[0][:, 3])
        n = len(trace0)
        for name, s1 in (("network (the analysis)", top(trace0, 0.5)),
                         ("all N", top(np.nan_to_num(trace0), 0.5, n))):
            etas, first = [], None
            for k in range(1, stress.shape[0]):
                s = stress[k]
                valid = np.isfinite(s[:, 1]) & (np.abs(s).sum(1) > 0)
                first = valid.sum() if first is None else first
                if valid.sum() < 0.1 * first:
                    continue
                s2 = top(np.where(valid, np.maximum(abs(s[:, 1]), abs(s[:, 2])), np.nan), 0.3)
                etas.append((s1 & s2).sum() / s2.sum())
            print("%s: S1 over %-23s |S1| %4d  eta minimum %.3f  first frame %.3f"
                  % (path, name, s1.sum(), min(etas), etas[0]))


if __name__ == "__main__":
    main(sys.argv[1:])
