#!/usr/bin/env python3
"""Control for the eta minimum at u_impact = 1000: where in the run the minimum
falls and how many particles eta rests on there (N(S2), the eta_count column),
for the five realizations' records of the last reproduce run; with --dt, the
same case rerun at half the step (dt_hertz_fraction 0.01 instead of 0.02)."""
import csv, json, os, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, "build/rubble")
RECS = {"r1": ROOT + "/out/reproduce/bidisp_u1000/record.h5"}
AGGS = {"r1": ROOT + "/scenarios/aggregates/bidisperse_3000.h5"}
for k, s in enumerate([3001, 3002, 3003, 3004], start=2):
    RECS["r%d" % k] = ROOT + "/out/reproduce/realization_%d/bidisp_u1000/record.h5" % k
    AGGS["r%d" % k] = ROOT + "/out/reproduce/realizations/bidisperse_3000_seed%d.h5" % s


def analyze(rec, out):
    if not os.path.exists(out + "/propagation.csv"):
        subprocess.run(["nice", "-n", "5", EXE, "analyze", rec, "-o", out, "--json"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return [{k: float(v) for k, v in r.items()} for r in
            csv.DictReader(open(out + "/propagation.csv"))]


def rerun(r, d, sets, threads=1):
    """The u = 1000 case on realization r into folder d (no render, gravity
    every step as reproduce runs it), with these extra --set overrides;
    skipped when d already holds its record."""
    if os.path.exists(d + "/record.h5"):
        return
    cmd = ["nice", "-n", "5", EXE, "run", ROOT + "/scenarios/paper/bidisp_u1000.toml", "-o", d,
           "--force", "--no-render", "--threads", str(threads),
           "--set", "particles.aggregate=\"%s\"" % AGGS[r], "--set", "effects.gravity_every=1"]
    for kv in sets:
        cmd += ["--set", kv]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def summary(rows, n):
    post = [r for r in rows if r["tau"] > 0 and r["eta"] == r["eta"]]
    m = min(post, key=lambda r: r["eta"])
    s2_0 = rows[0]["eta_count"]
    out = {"eta_min": m["eta"], "tau_at_min": m["tau"], "n_s2_at_min": m["eta_count"],
           "n_s2_frame0": s2_0, "zero_coord_at_min": m["zero_coordination"] / n}
    for frac in (0.5, 0.1):
        ok = [r for r in post if r["eta_count"] >= frac * s2_0]
        if ok:
            mm = min(ok, key=lambda r: r["eta"])
            out["eta_min_s2_ge_%g" % frac] = mm["eta"]
            out["tau_at_min_s2_ge_%g" % frac] = mm["tau"]
            out["last_tau_s2_ge_%g" % frac] = max(r["tau"] for r in ok)
    return out


def main():
    res = {}
    for r, rec in RECS.items():
        rows = analyze(rec, ROOT + "/out/ctl/eta/%s" % r)
        res[r] = summary(rows, 3000)
        print(r, json.dumps(res[r]), flush=True)
    if "--dt" in sys.argv:
        for r in sys.argv[sys.argv.index("--dt") + 1:]:
            d = ROOT + "/out/ctl/eta_dt/%s" % r
            rerun(r, d, ["run.dt_hertz_fraction=0.01"])
            rows = analyze(d + "/record.h5", d + "/analysis")
            base = analyze(RECS[r], ROOT + "/out/ctl/eta/%s" % r)
            s = summary(rows, 3000)
            # eta at the same tau in both runs (nearest frame), early part
            diffs = []
            for b in base:
                if b["tau"] <= 0 or b["eta"] != b["eta"]:
                    continue
                near = min(rows, key=lambda x: abs(x["tau"] - b["tau"]))
                if near["eta"] == near["eta"]:
                    diffs.append((b["tau"], abs(near["eta"] - b["eta"])))
            s["max_abs_eta_diff_tau_le_2e-3"] = max(d_ for t, d_ in diffs if t <= 2e-3)
            s["max_abs_eta_diff_all"] = max(d_ for t, d_ in diffs)
            print(r, "dt/2", json.dumps(s), flush=True)


if __name__ == "__main__":
    main()
