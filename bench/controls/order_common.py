"""What the order controls share (ctl_order.py, ctl_sense.py,
ctl_geometry.py): the realizations, the four places of particle II, and D
read at a tau between frames."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, "build", "rubble")
CTL = os.path.join(ROOT, "out", "ctl")
# r1 is the shipped aggregate, r2-r5 the cached realizations of
# `rubble reproduce --realizations 5` (seeds 3001-3004).
AGGS = {"r1": ROOT + "/scenarios/aggregates/bidisperse_3000.h5"}
for _k, _seed in enumerate([3001, 3002, 3003, 3004], start=2):
    AGGS["r%d" % _k] = ROOT + "/out/reproduce/realizations/bidisperse_3000_seed%d.h5" % _seed
# Particle II: the caged d = 10 m chain particle nearest these points (m).
POINTS = {"p0": "[40.0,-40.0]", "p1": "[-40.0,40.0]", "p2": "[40.0,40.0]", "p3": "[-40.0,-40.0]"}


def D_at(rows, tau):
    """D at tau from (tau, D) rows, linear between the bracketing frames."""
    if tau <= rows[0][0]:
        return rows[0][1]
    for k in range(1, len(rows)):
        if rows[k][0] >= tau:
            w = (tau - rows[k - 1][0]) / (rows[k][0] - rows[k - 1][0])
            return rows[k - 1][1] + w * (rows[k][1] - rows[k - 1][1])
    return rows[-1][1]
