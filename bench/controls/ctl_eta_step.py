#!/usr/bin/env python3
"""Control for eta's minimum at u = 1000: the paper's step. Our runs pick dt
from the Hertz time at the impact speed (dt_hertz_fraction 0.02: 4.83e-7 t0
at u = 1000); the paper steps every case with dt = 2.66e-6 t0 (its u_w
window, 50 steps = 1.33e-4 t0), 5.5x coarser at u = 1000 (~9 steps per
collision at 5 m/s). Each realization's u = 1000 case rerun at the paper's
step, frames every 5 steps (1.33e-5 t0, near the default run's 1.2e-5), and
eta's minimum read as the REPORT reads it.
Usage: ctl_eta_step.py [r1 r2 ...]"""
import sys

from ctl_eta import AGGS, RECS, ROOT, analyze, rerun, summary


def main():
    for r in sys.argv[1:] or list(AGGS):
        d = ROOT + "/out/ctl/eta_step/%s" % r
        rerun(r, d, ["run.dt_t0=2.66e-6", "output.every_steps=5"], threads=2)
        paper = summary(analyze(d + "/record.h5", d + "/analysis"), 3000)
        ours = summary(analyze(RECS[r], ROOT + "/out/ctl/eta/%s" % r), 3000)
        print(r, "eta minimum (S2 >= 10%%): our step %.3f, the paper's %.3f; "
              "at tau %.2e / %.2e" % (ours["eta_min_s2_ge_0.1"], paper["eta_min_s2_ge_0.1"],
                                      ours["tau_at_min_s2_ge_0.1"],
                                      paper["tau_at_min_s2_ge_0.1"]), flush=True)


if __name__ == "__main__":
    main()
