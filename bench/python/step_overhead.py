#!/usr/bin/env python3
"""What Python adds to stepping: 1000 steps of the N = 3000 aggregate.

    PYTHONPATH=build/python python3 bench/python/step_overhead.py [--rounds 5] [--threads 1]
        [--program build/rubble] [--out bench/results/python-overhead-DATE.txt]

Three worlds loaded from the same aggregate, with the same warm-up, advance
side by side in one process, in chunks of 50 steps whose order rotates
(A B C, B C A, ...): (a) w.step(50), the C++ loop (the engine alone, the
interpreter lock released); (b) 50 calls w.step() from a Python loop,
reading the position view and the kinetic energy after each (what a Python
driver does); (c) 50 bare w.step() calls. Their states stay bitwise equal
(the same work). With --program, also `rubble bench step` on the same
aggregate and gravity settings (another process: the C++ program's build of
the engine, also World::step(50) runs). Prints the ratios to (a), round by
round, and their medians; --out also writes the lines to a file (with the
command and the machine's load).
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


def bare_loop(w, steps):
    for _ in range(steps):
        w.step()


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

    ratios_b, ratios_c, ratios_d, ratios_e, cpu_b, cpu_e = [], [], [], [], [], []
    chunk = 50
    loops = {"cxx": lambda w, k: w.step(k), "python": python_loop, "bare": bare_loop}
    for r in range(a.rounds):
        # Three worlds from the same state, advanced side by side in chunks
        # of 50 steps, A B C, B C A, C A B, ...: a change of the machine's
        # load hits all three alike. They do the same work (checked by hash).
        worlds = {m: rubble.load_aggregate(a.aggregate, threads=a.threads) for m in loops}
        for w in worlds.values():
            w.step(a.warmup)
        times = dict.fromkeys(loops, 0.0)
        cpu = dict.fromkeys(loops, 0.0)  # process CPU time: what preemption does not inflate
        modes = list(loops)
        for c in range(a.steps // chunk):
            for m in modes[c % 3:] + modes[:c % 3]:
                t, c0 = time.perf_counter(), time.process_time()
                loops[m](worlds[m], chunk)
                times[m] += time.perf_counter() - t
                cpu[m] += time.process_time() - c0
        hashes = {m: w.state_hash() for m, w in worlds.items()}
        assert len(set(hashes.values())) == 1, "the loops did different work"
        w = worlds["cxx"]
        line = (f"round {r}: step({chunk}) x {a.steps // chunk} {times['cxx']:.3f} s, python loop "
                f"{times['python']:.3f} s ({times['python'] / times['cxx']:.4f}), bare loop "
                f"{times['bare']:.3f} s ({times['bare'] / times['cxx']:.4f})")
        ratios_b.append(times["python"] / times["cxx"])
        ratios_e.append(times["bare"] / times["cxx"])
        cpu_b.append(cpu["python"] / cpu["cxx"])
        cpu_e.append(cpu["bare"] / cpu["cxx"])
        line += f"; CPU time: python loop {cpu_b[-1]:.4f}, bare loop {cpu_e[-1]:.4f}"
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
    say(f"median: python loop / step(50) = {statistics.median(ratios_b):.4f}")
    say(f"median: bare loop / step(50) = {statistics.median(ratios_e):.4f}")
    say(f"median CPU time: python loop / step(50) = {statistics.median(cpu_b):.4f}, "
        f"bare loop / step(50) = {statistics.median(cpu_e):.4f}")
    if ratios_c:
        say(f"median: python loop / rubble bench step = {statistics.median(ratios_c):.4f}")
        say(f"median: step(50) / rubble bench step = {statistics.median(ratios_d):.4f}")
    say(f"load average after: {os.getloadavg()[0]:.2f}")
    if a.out:
        pathlib.Path(a.out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
