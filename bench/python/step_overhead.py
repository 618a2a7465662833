#!/usr/bin/env python3
"""What Python adds to stepping: 1000 steps of the N = 3000 aggregate.

    PYTHONPATH=build/python python3 bench/python/step_overhead.py [--rounds 5] [--threads 1]
        [--program build/rubble] [--out bench/results/python-overhead-DATE.txt]

Alternates, in one process, (a) one call w.step(1000) (the C++ loop: the
engine alone) and (b) 1000 calls w.step() from a Python loop, reading the
position view and the kinetic energy after each (what a Python driver
does), both from the same loaded aggregate with the same warm-up; with
--program also (c) `rubble bench step` on the same aggregate and settings
(another process: the C++ program's build of the engine). Prints the ratio
of each to (a), round by round, and the medians. The states after (a) and
(b) must be bitwise equal (the same work). --out also writes the printed lines to a file, after the
command line and the machine's load.
"""
import argparse
import json
import os
import pathlib
import sys
import statistics
import subprocess
import time

import rubble

HERE = pathlib.Path(__file__).resolve().parents[2]


def python_loop(w, steps):
    x = w.x
    s = 0.0
    for _ in range(steps):
        w.step()
        s += x[0] + w.kinetic_energy()
    return s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--aggregate", default=str(HERE / "scenarios/aggregates/bidisperse_3000.h5"))
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--program", default="")
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    lines = []

    def say(line):
        print(line, flush=True)
        lines.append(line)

    say("command: " + " ".join(sys.argv))
    say(f"load average before: {os.getloadavg()[0]:.2f}")

    ratios_b, ratios_c, ratios_d = [], [], []
    for r in range(a.rounds):
        times = {}
        hashes = {}
        # A B, B A, ...: a drift of the machine's load favours neither.
        for mode in ("cxx", "python") if r % 2 == 0 else ("python", "cxx"):
            w = rubble.load_aggregate(a.aggregate, threads=a.threads)
            w.step(a.warmup)
            t = time.perf_counter()
            if mode == "cxx":
                w.step(a.steps)
            else:
                python_loop(w, a.steps)
            times[mode] = time.perf_counter() - t
            hashes[mode] = w.state_hash()
        assert hashes["cxx"] == hashes["python"], "the two loops did different work"
        line = (f"round {r}: step({a.steps}) {times['cxx']:.3f} s, python loop "
                f"{times['python']:.3f} s ({times['python'] / times['cxx']:.4f})")
        ratios_b.append(times["python"] / times["cxx"])
        if a.program:
            # The same work: `rubble bench step` sets tree gravity (theta 0.5)
            # itself, refreshed every --gravity-every steps; give it the
            # aggregate's own cadence, and only one latency step.
            eff = w.definition.effects
            assert eff.tree_theta == 0.5 and eff.viscous_damping == 0, "bench step differs"
            out = subprocess.run(
                [a.program, "bench", "step", "--source", "file", "--aggregate", a.aggregate,
                 "--n", "3000", "--steps", str(a.steps), "--warmup", str(a.warmup),
                 "--threads", str(a.threads), "--strike", "0", "--latency-steps", "1",
                 "--gravity-every", str(eff.gravity_every), "--json"],
                check=True, capture_output=True, text=True).stdout
            row = json.loads(out.strip().splitlines()[-1])
            cxx_program = row["full_ms"] * 1e-3 * a.steps
            ratios_c.append(times["python"] / cxx_program)
            ratios_d.append(times["cxx"] / cxx_program)
            line += (f", rubble bench step {cxx_program:.3f} s (python loop / it "
                     f"{ratios_c[-1]:.4f}, step({a.steps}) / it {ratios_d[-1]:.4f})")
        say(line)
    say(f"median: python loop / step({a.steps}) = {statistics.median(ratios_b):.4f}")
    if ratios_c:
        say(f"median: python loop / rubble bench step = {statistics.median(ratios_c):.4f}")
        say(f"median: step({a.steps}) / rubble bench step = {statistics.median(ratios_d):.4f}")
    say(f"load average after: {os.getloadavg()[0]:.2f}")
    if a.out:
        pathlib.Path(a.out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
