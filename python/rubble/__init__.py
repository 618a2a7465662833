"""rubble: 2D soft-sphere DEM of self-gravitating rubble-pile aggregates.

The C++ engine of the `rubble` tool in Python::

    import rubble
    w = rubble.load_checkpoint("scenarios/aggregates/bidisperse_500.h5")
    w.set_velocity(0, 0.05, 0.0)
    w.step(1000)
    w.x, w.vx                 # read-only numpy views of the world's state
    w.contacts()["fn"]        # structured array of the touching pairs

    rubble.run_scenario("scenarios/bidisperse_u10.toml", "out/u10",
                        progress=lambda step, total, t: print(step, total))
    res = rubble.analyze("out/u10/record.h5")   # the numbers of `rubble analyze --json`
    res["propagation"]["D"]                      # and its arrays
"""

import os as _os

# The `rubble` program starts OpenMP with a short spin wait (see cli/main.cpp:
# the step's threads meet several times per step); libgomp reads it once, when
# it loads with the extension below.
_os.environ.setdefault("GOMP_SPINCOUNT", "10000")

from ._rubble import (  # noqa: E402
    Effects,
    Error,
    GravityMethod,
    GravityMode,
    Material,
    Record,
    World,
    WorldDef,
    WorldState,
    contact_dtype,
    default_world_def,
    load_checkpoint,
    render_frame,
    run_scenario,
    save_checkpoint,
    units,
    write_xdmf,
)

__all__ = [
    "Effects", "Error", "GravityMethod", "GravityMode", "Material", "Record", "World",
    "WorldDef", "WorldState", "analyze", "contact_dtype", "default_world_def",
    "load_aggregate", "load_checkpoint", "render_frame", "run_scenario", "save_checkpoint",
    "units", "write_xdmf", "SLIDING", "ROLLING",
]

SLIDING = 1  # contact flag bit 0: tangential force at its Coulomb cap
ROLLING = 2  # contact flag bit 1: rolling torque at its cap


def load_aggregate(path, threads=0):
    """The world of an aggregate file written by `rubble form` (at rest)."""
    return load_checkpoint(path, threads)


def analyze(record, out=None, *, alpha=0.01, u_threshold=0.0, chain_fraction=0.5, s1=0.5,
            s2=0.3, window_t0=1.33e-4, bin_width=1.0, trace_threshold=100.0, histogram_bins=40,
            impact_particle=-1, impact_direction=None, u_impact=0.0):
    """`rubble analyze RECORD --json` as a dict, with the arrays of its analysis.h5.

    The keyword arguments are the command's options. The result holds every key
    of the JSON object, plus "structure" (area, stress, trace, chain, rattler,
    coordination, histogram_edges, histogram_density: numpy arrays of frame 0)
    and, for records with more than one frame, "propagation" (step, tau, D,
    D_sector (F, 8), moving, u_w, eta, eta_all_n, eta_count, sliding, rolling,
    failures_chain_pair, zero_coordination, scattered, moving_chain,
    moving_chain_chance, responded, responded_chain, responded_chain_chance,
    reach, eta_reached_count, eta_reached_s1 per frame: the columns of
    propagation.csv; response_tau per particle). With `out` the
    command's files (CSV, summary.json, analysis.h5) are kept there; without,
    they are written to a temporary folder and removed.
    """
    import json
    import shutil
    import tempfile

    import h5py

    tmp = None
    if out is None:
        tmp = tempfile.mkdtemp(prefix="rubble-analyze-")
        out = tmp
    try:
        text = _rubble_analyze(
            str(record), str(out), float(alpha), float(u_threshold), float(chain_fraction),
            float(s1), float(s2), float(window_t0), float(bin_width), float(trace_threshold),
            int(histogram_bins), int(impact_particle),
            [] if impact_direction is None else [float(v) for v in impact_direction],
            float(u_impact))
        result = json.loads(text)
        with h5py.File(_os.path.join(str(out), "analysis.h5"), "r") as f:
            for group in ("structure", "propagation"):
                if "analysis/" + group in f:
                    g = f["analysis/" + group]
                    result[group] = {k: g[k][()] for k in g.keys()}
        return result
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


from ._rubble import _analyze_json as _rubble_analyze  # noqa: E402
