#!/usr/bin/env bash
# Control for eta's minimum at u = 1000: the shipped case with one contact
# parameter changed at a time (the aggregate as shipped), eta's minimum over
# the frames where S2 keeps >= 10% of its pre-impact count (ctl_shear.py's
# "lab" measure, the analysis's own). Outputs: out/ctl/u1000_mat/.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=out/ctl/u1000_mat
for v in material.restitution=0.4 material.restitution=0.2 material.restitution=0.7 \
         material.friction=0.5 material.friction=2.0 material.shape_beta=0.4 \
         material.shape_beta=1.6 material.youngs_modulus=5e10; do
  d="$out/${v//[.=]/_}"
  build/rubble run scenarios/paper/bidisp_u1000.toml -o "$d" --force --no-render --set "$v" >/dev/null 2>&1
  eta=$(PYTHONPATH=build/python /usr/bin/python3 bench/controls/ctl_shear.py "$d/record.h5" |
        /usr/bin/python3 -c 'import json, sys; print("%.3f" % json.loads(sys.stdin.read().split(" ", 1)[1])["lab"]["eta_min_s2_ge_0.1"])')
  echo "$v eta_min $eta"
done
