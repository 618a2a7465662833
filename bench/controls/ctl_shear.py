#!/usr/bin/python3
"""Control for eta's shear measure: S2 = top 30% of max(|s12|, |s21|) in the
lab x-y frame (the analysis), the same in axes turned by 22.5 and 45 degrees,
the frame-free maximum shear sqrt(((s11 - s22)/2)^2 + ((s12 + s21)/2)^2),
|s12| alone, |s21| alone, the symmetric part |s12 + s21| / 2, and the
change since the impact max(|s12 - s12_0|, |s21 - s21_0|). S1 = top 50% of
pre-impact |Tr| (frame 0). Run with PYTHONPATH=build/python."""
import json, sys
import numpy as np
import rubble


def top(v, frac):
    ok = np.isfinite(v)
    vals = v[ok]
    if len(vals) == 0:
        return np.zeros(len(v), bool)
    k = int(np.floor(frac * len(vals) + 1e-9))
    out = np.zeros(len(v), bool)
    if k <= 0:
        return out
    thr = np.sort(vals)[len(vals) - k]
    out[ok] = vals >= thr
    return out


def measures(s, s0):
    sxx, sxy, syx, syy = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
    out = {"lab": np.maximum(np.abs(sxy), np.abs(syx))}
    out["s12"] = np.abs(sxy)
    out["s21"] = np.abs(syx)
    out["symmetric"] = np.abs(sxy + syx) / 2
    out["change"] = np.maximum(np.abs(sxy - s0[:, 1]), np.abs(syx - s0[:, 2]))
    for deg in (22.5, 45.0):
        c, n = np.cos(np.radians(deg)), np.sin(np.radians(deg))
        # s' = R s R^T with R the rotation of the axes by deg
        a12 = -c * n * sxx + c * c * sxy - n * n * syx + n * c * syy
        a21 = -c * n * sxx - n * n * sxy + c * c * syx + n * c * syy
        out["rot%g" % deg] = np.maximum(np.abs(a12), np.abs(a21))
    out["invariant"] = np.sqrt(((sxx - syy) / 2) ** 2 + ((sxy + syx) / 2) ** 2)
    return out


def main(path):
    r = rubble.Record(path)
    f0 = r.frame(0)
    s0 = np.asarray(f0["stress"]).reshape(-1, 4)
    s1 = top(np.abs(s0[:, 0] + s0[:, 3]), 0.5)
    n2_0 = None
    res = {}
    times = r.times()
    t0 = times[0]
    for k in range(1, len(r)):
        s = np.asarray(r.frame(k)["stress"]).reshape(-1, 4)
        for name, v in measures(s, s0).items():
            s2 = top(v, 0.3)
            n2 = int(s2.sum())
            if name == "lab" and n2_0 is None:
                n2_0 = int(top(measures(s0, s0)["lab"], 0.3).sum())
            eta = (s2 & s1).sum() / n2 if n2 else np.nan
            res.setdefault(name, []).append((k, eta, n2))
    out = {}
    for name, rows in res.items():
        ok = [x for x in rows if x[2] >= 0.1 * n2_0 and np.isfinite(x[1])]
        allr = [x for x in rows if np.isfinite(x[1])]
        out[name] = {"eta_min": min(x[1] for x in allr),
                     "eta_min_s2_ge_0.1": min(x[1] for x in ok),
                     "frame_at_min_s2_ge_0.1": min(ok, key=lambda x: x[1])[0]}
    print(path, json.dumps(out), flush=True)


if __name__ == "__main__":
    for p in sys.argv[1:]:
        main(p)
