#!/usr/bin/env python3
"""The ParaView recipe of docs/paraview.md, run as written: records a short
strike, copies the page's python code block into a file, runs it with
pvbatch under a virtual X server, and checks the PNG: grey particles with
chains drawn over them in colour.

    paraview_recipe.py RUBBLE_PROGRAM SOURCE_DIR WORK_DIR

Exits 77 (CTest: skipped) when pvbatch or xvfb-run is missing.
"""
import pathlib
import re
import shutil
import subprocess
import sys

SKIP = 77

SCENARIO = """
[scenario]
name = "paraview_recipe"
[particles]
aggregate = "{aggregate}"
[impact]
target = "surface"
polar_angle_deg = 90
direction = "center"
u_impact = 10
[run]
duration_t0 = 6.3e-4
threads = 1
[output]
every_steps = 40
fields = ["contacts"]
"""


def main():
    program, source, work = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    pvbatch, xvfb = shutil.which("pvbatch"), shutil.which("xvfb-run")
    if not pvbatch or not xvfb:
        print("skipped: needs pvbatch and xvfb-run (scripts/deps --viewers)")
        return SKIP
    work.mkdir(parents=True, exist_ok=True)
    scenario = work / "strike.toml"
    scenario.write_text(SCENARIO.format(
        aggregate=source / "scenarios" / "aggregates" / "bidisperse_500.h5"))
    subprocess.run([program, "run", str(scenario), "-o", str(work / "run"), "--force"],
                   check=True, stdout=subprocess.DEVNULL)
    xmf = work / "run" / "record.xmf"

    page = (source / "docs" / "paraview.md").read_text()
    blocks = re.findall(r"```python\n(.*?)\n```", page, re.S)
    assert len(blocks) == 1, f"docs/paraview.md: {len(blocks)} python blocks, expected 1"
    script = work / "chains.py"
    script.write_text(blocks[0] + "\n")

    # Xvfb can lose the race for a display number on a busy machine: retry.
    png = work / "chains.png"
    for attempt in range(3):
        png.unlink(missing_ok=True)
        r = subprocess.run([xvfb, "-a", "-s", "-screen 0 1600x1600x24", pvbatch, str(script),
                            str(xmf), str(png)], capture_output=True, text=True, timeout=600)
        if r.returncode == 0 and png.exists():
            break
        print(f"attempt {attempt + 1}: exit {r.returncode}\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
    else:
        return 1
    print(r.stdout.strip())
    return check_picture(png)


def check_picture(png):
    import matplotlib.image
    import numpy as np

    img = matplotlib.image.imread(str(png))[..., :3]
    assert img.shape[:2] == (1200, 1200), img.shape
    hi, lo = img.max(axis=2), img.min(axis=2)
    white = (lo > 0.97).mean()
    grey = ((hi - lo < 0.05) & (hi > 0.35) & (hi < 0.95)).mean()  # lit spheres
    colour = (hi - lo > 0.25).mean()  # viridis tubes (and the colour bar)
    # The chains lie over the particles: coloured pixels with grey pixels
    # next to them, inside the picture (not only the colour bar at the right).
    inner = (hi - lo > 0.25)[100:1100, 100:1000]
    print(f"{png}: white {white:.3f}, grey {grey:.3f}, colour {colour:.3f}, "
          f"colour inside {inner.mean():.3f}")
    ok = white > 0.2 and grey > 0.05 and inner.mean() > 0.01
    if not ok:
        print("the picture does not show coloured chains over grey particles")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
