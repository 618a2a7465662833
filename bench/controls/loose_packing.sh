#!/usr/bin/env bash
# The u = 1 and u = 1000 surface impacts on the earlier loose packing
# (bidisperse_3000.h5 of commit 75e6771: Table 1's beta throughout, Z 2.76,
# filling 0.770), with the settings `rubble reproduce` uses; then analyze.
set -euo pipefail
cd "$(dirname "$0")/../.."
mkdir -p out/ctl/oldagg out/ctl/oldpack
git show 75e6771:scenarios/aggregates/bidisperse_3000.h5 > out/ctl/oldagg/old_bidisperse_3000.h5
for c in bidisp_u1000 bidisp_u1; do
  d=out/ctl/oldpack/$c
  nice -n 5 build/rubble run scenarios/paper/$c.toml -o $d --force --no-render --threads 1 \
    --set particles.aggregate="\"$PWD/out/ctl/oldagg/old_bidisperse_3000.h5\"" \
    --set effects.gravity_every=1 > $d.log 2>&1
  nice -n 5 build/rubble analyze $d/record.h5 -o $d/analysis --json > $d/analysis.json
done
