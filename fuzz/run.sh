#!/bin/sh
# fuzz/run.sh — runs the fuzz targets one after the other, each for a bounded
# time, and prints libFuzzer's final statistics (executions, corpus) per
# target. Opt-in, not part of CTest: build the targets first (fuzz/README.md).
#
#   fuzz/run.sh BUILD_FUZZ_DIR SECONDS_PER_TARGET [TARGET...]
#   e.g. fuzz/run.sh build-fuzz-cli 600 fuzz_scenario fuzz_cli fuzz_hdf5
#
# Corpora and artifacts go to BUILD_FUZZ_DIR/fuzz/{corpus_*,artifacts}; the
# log of each target to BUILD_FUZZ_DIR/fuzz/TARGET.log. Exit status: 1 if a
# target stopped with a finding (an artifact is named in its log).
set -eu
build=$(cd "$1" && pwd)
seconds=$2
shift 2
[ $# -gt 0 ] || set -- fuzz_scenario fuzz_cli fuzz_hdf5
src=$(cd "$(dirname "$0")/.." && pwd)
cd "$build/fuzz"
mkdir -p artifacts corpus_scenario corpus_cli corpus_hdf5
[ -n "$(ls corpus_scenario)" ] || cp "$src"/scenarios/*.toml "$src"/scenarios/aggregates/*.toml corpus_scenario/
if [ -z "$(ls corpus_cli)" ]; then
  # One seed per subcommand: arguments separated by newlines.
  printf 'run\nscenario.toml\n-o\nout\n--threads\n2\n--max-steps\n10' > corpus_cli/run
  printf 'run\ns.toml\n--from\nr.h5\n--frame\n3' > corpus_cli/from
  printf 'render\nr.h5\n--frames\n0-5\n--size\n64x48\n--force' > corpus_cli/render
  printf 'analyze\nr.h5\n--alpha\n0.01\n--histogram-bins\n50' > corpus_cli/analyze
  printf 'form\nf.toml\n-o\na.h5\n--threads\n1' > corpus_cli/form
  printf 'collide\n--d1\n10\n--speed\n0.05' > corpus_cli/collide
  printf 'export\nr.h5\n--format\nxyz\n-o\nx.xyz' > corpus_cli/export
  printf 'sweep\ns.toml\n--jobs\n2\n--list' > corpus_cli/sweep
  printf 'bench\nstep\n--n\n100' > corpus_cli/bench
  printf 'reproduce\n--quick\n-o\nout' > corpus_cli/reproduce
fi
# The checkpoint seed alone (17 KB): the record seed (400 KB) runs a few
# executions per second.
[ -n "$(ls corpus_hdf5)" ] || [ ! -x ./fuzz_make_seeds ] ||
  { ./fuzz_make_seeds corpus_hdf5 && rm -f corpus_hdf5/record.h5; }
status=0
for t in "$@"; do
  case $t in
    fuzz_scenario) args="-dict=$src/fuzz/scenario.dict -max_len=4096 corpus_scenario" ;;
    fuzz_cli) args="-max_len=1024 corpus_cli" ;;
    # libhdf5 1.10 leaks on some failing opens (README, Findings).
    # and hangs on a damaged global heap: forked, timeouts noted and passed.
    fuzz_hdf5) args="-max_len=20000 -timeout=10 -detect_leaks=0 -fork=1 -ignore_timeouts=1 -ignore_crashes=1 corpus_hdf5" ;;
    *) echo "unknown target $t" >&2; exit 2 ;;
  esac
  leaks=1
  [ "$t" != fuzz_hdf5 ] || leaks=0
  # shellcheck disable=SC2086
  ASAN_OPTIONS=detect_leaks=$leaks HDF5_USE_FILE_LOCKING=FALSE nice -n 10 "./$t" \
    -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix=artifacts/ $args \
    >"$t.log" 2>&1 || status=1
  # Executions: the final statistics, or (-fork) the last status line.
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$t.log" | tail -n 1)
  [ -n "$runs" ] || runs=$(sed -n 's/^#\([0-9]*\): cov.*/\1/p' "$t.log" | tail -n 1)
  printf '%s: %s executions in %s s, corpus %s files\n' "$t" "$runs" "$seconds" \
    "$(ls "corpus_${t#fuzz_}" 2>/dev/null | wc -l)"
done
exit $status
