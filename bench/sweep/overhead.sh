#!/usr/bin/env bash
# The sweep machinery's cost per case and the speed-up of two ranks, measured
# side by side on this machine (ratios only: the machine is shared).
#   bench/sweep/overhead.sh [BUILD_DIR] [OUT_DIR] [CASES]
# ROUNDS=R (default 3) repeats the whole comparison.
# Cases: quickstart.toml (u_impact = 10 on the N = 500 aggregate, one
# thread), CASES (default 12) identical realizations (the seed does not change
# a run on an aggregate file). A case takes about a second, so with few cases
# the launcher's start-up (mpirun ~0.5 s) and the last case's tail, when one
# worker idles, dominate the two-rank ratio; a real sweep has many cases.
# Per case, a sweep runs `rubble run` + `rubble analyze` in its worker
# processes; the overhead is the sweep's time per case beyond those two
# commands run by hand. mpirun: --bind-to none, since
# each rank starts its own worker processes (bound to one core, a rank would
# keep its --jobs workers on that core).
set -euo pipefail
build=${1:-build}
out=${2:-out/bench_sweep}
cases=${3:-12}
rubble="$build/rubble"
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$out"
rm -rf "$out"/run* "$out"/sw*
cat > "$out/cases.toml" <<EOT
[sweep]
scenario = "$root/scenarios/quickstart.toml"
metrics = ["D_final", "eta_min"]
threads = 1
[[axis]]
key = "scenario.seed"
values = [$(seq -s, 1 "$cases")]
EOT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Wall time and CPU time (user + sys of the whole process tree: the machine's
# load moves the first much more than the second).
timed() {  # prints "WALL CPU"
  /usr/bin/time -f "%e %U %S" -o "$out/time.txt" "$@" >/dev/null 2>&1 || true
  awk '{printf "%.3f %.3f", $1, $2 + $3}' "$out/time.txt"
}
by_hand() {  # the cases: run + analyze, one after the other
  timed bash -c "for k in $(seq -s " " 1 "$cases"); do
    '$rubble' run '$root/scenarios/quickstart.toml' --no-render --threads 1 -o '$out/run$1_'\$k
    '$rubble' analyze '$out/run$1_'\$k/record.h5 --json; done"
}
swept() {  # $1 tag, $2 launcher ("" or mpirun ...), rest: sweep options
  local tag=$1 launcher=$2; shift 2
  timed $launcher "$rubble" sweep "$out/cases.toml" -o "$out/sw$tag" --no-plots --quiet "$@"
}
ratio() { echo "$1 / $2" | bc -l | cut -c1-5; }
for round in $(seq 1 "${ROUNDS:-3}"); do
  read -r hw hc <<< "$(by_hand "$round")"
  read -r s1w s1c <<< "$(swept "j1_$round" "" --jobs 1)"
  read -r s2w s2c <<< "$(swept "j2_$round" "" --jobs 2)"
  read -r m1w m1c <<< "$(swept "m1_$round" "mpirun -n 1 --bind-to none")"
  read -r m2w m2c <<< "$(swept "m2_$round" "mpirun -n 2 --oversubscribe --bind-to none")"
  echo "round $round (load $(cut -d' ' -f1 /proc/loadavg)): wall/CPU s: by hand $hw/$hc | jobs 1 $s1w/$s1c, jobs 2 $s2w/$s2c | mpirun -n 1 $m1w/$m1c, -n 2 $m2w/$m2c"
  echo "  sweep CPU per case beyond by hand: $(echo "($s1c - $hc) / $cases" | bc -l | cut -c1-6) s = $(echo "100 * ($s1c - $hc) / $hc" | bc -l | cut -c1-5) % (wall: $(echo "100 * ($s1w - $hw) / $hw" | bc -l | cut -c1-5) %)"
  echo "  cases/hour: jobs 2 / jobs 1 = $(ratio "$s1w" "$s2w"), mpirun 2 / 1 = $(ratio "$m1w" "$m2w")"
done
