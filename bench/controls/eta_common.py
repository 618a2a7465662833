"""What the eta controls share: the top-fraction sets S1 and S2 as the
analysis forms them (the top `frac` of the finite values, of `n` if given)."""
import numpy as np


def top(v, frac, n=None):
    ok = np.isfinite(v)
    k = int(round(frac * (ok.sum() if n is None else n)))
    out = np.zeros(len(v), bool)
    out[np.argsort(-np.where(ok, v, -np.inf), kind="stable")[:k]] = True
    return out
