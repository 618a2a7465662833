#!/usr/bin/env python3
"""Form a small aggregate, strike it and plot D(tau), in plain Python.

    PYTHONPATH=build/python python3 examples/strike.py [-o out/strike] [--u-impact 10]
        [--form N | --aggregate FILE.h5]

Runs, through the module, the scenario a user would write for it: N
(default 150) bi-disperse 5 m / 10 m spheres formed by gravitational
collapse as the shipped aggregates are (the paper's protocol, Sec. 3.1), or
an existing aggregate (--aggregate, e.g. scenarios/aggregates/
bidisperse_500.h5); its surface particle at polar angle 90 degrees struck
toward the centre of mass at u_impact v0 (on an aggregate file, the paper's
step: 50 steps = 1.33e-4 t0; on a formed one, the default step), a frame
every 50 steps, into OUT/record.h5. Then D(tau) (Sec. 3.2: the mean distance from the
impact point of the particles faster than u_th = alpha * u_impact, over the
radius of gyration R_g) comes from rubble.analyze, the code of `rubble
analyze`: the example's numbers are the command's numbers for the same
record. Writes OUT/d_tau.csv and the plot OUT/d_tau.png (matplotlib, Agg).
"""
import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rubble  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent

SCENARIO = """[scenario]
name = "strike_py"
description = "examples/strike.py: u_impact = {u} surface impact toward the centre of mass"
seed = {seed}
[particles]
{particles}
[impact]
target = "surface"
polar_angle_deg = {polar}
direction = "center"
u_impact = {u}
[run]
duration_t0 = {tau_end}
{dt}
threads = {threads}
[output]
every_steps = 50
fields = ["contacts"]
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--out", default="out/strike")
    ap.add_argument("--form", type=int, default=150, metavar="N",
                    help="form an aggregate of N spheres first (default 150)")
    ap.add_argument("--seed", type=int, default=1, help="the formation's seed")
    ap.add_argument("--aggregate", help="strike this aggregate file instead of forming one")
    ap.add_argument("--u-impact", type=float, default=10.0)
    ap.add_argument("--polar-angle", type=float, default=90.0, help="impact point (degrees)")
    ap.add_argument("--alpha", type=float, default=0.01)
    ap.add_argument("--tau-end", type=float, default=3e-3, help="duration in t0")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    if args.aggregate:
        particles = f'aggregate = "{pathlib.Path(args.aggregate).resolve()}"'
    else:
        # Formed in the run, as `rubble form` would (the shipped aggregates'
        # recipe: scenarios/aggregates/bidisperse_500.toml).
        particles = (f'distribution = "bidisperse"\ncount = {args.form}\n'
                     'diameters = [5.0, 10.0]\n[formation]\ncollapse_shape_beta = 0.1')
    scenario = os.path.join(args.out, "strike.toml")
    with open(scenario, "w") as f:
        # The paper's step for the N ~ 3000 aggregates' units; a formed small
        # aggregate (smaller t0) takes the default, a fraction of the
        # Hertz collision time at the impact speed.
        dt = "dt_t0 = 2.66e-6" if args.aggregate else ""
        f.write(SCENARIO.format(particles=particles, seed=args.seed, u=args.u_impact, dt=dt,
                                polar=args.polar_angle, tau_end=args.tau_end,
                                threads=args.threads))
    run = rubble.run_scenario(scenario, args.out, overwrite=True, log=print)
    p = rubble.analyze(run["record"], alpha=args.alpha)["propagation"]
    taus, ds = np.asarray(p["tau"]), np.asarray(p["D"])

    np.savetxt(os.path.join(args.out, "d_tau.csv"), np.column_stack([taus, ds]), delimiter=",",
               header="tau,D", comments="")
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=120)
    ax.plot(taus, ds, "-o", ms=3)
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel(r"$D(\tau)$")
    ax.set_title(f"N = {len(rubble.Record(run['record']).statics['radius'])}, "
                 f"u_impact = {args.u_impact:g}")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "d_tau.png"))
    print(f"{len(taus)} frames, D final {ds[-1]:.3f} -> {args.out}/d_tau.png")


if __name__ == "__main__":
    main()
