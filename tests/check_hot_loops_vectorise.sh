#!/usr/bin/env bash
# check_hot_loops_vectorise.sh BUILD_DIR SOURCE_DIR FILE...
#
# Every `#pragma omp simd` loop in the engine is a hot loop written to run in
# SIMD lanes. If the compiler leaves one scalar (a select it cannot
# if-convert on this CPU, say), results stay the same and only the speed
# drops, 2-3x: nothing else would notice. This recompiles each FILE with its
# own command from BUILD_DIR/compile_commands.json plus
# -fopt-info-vec-all and fails unless every instantiation of every such loop
# (in the file or in the engine headers it includes) was vectorised.
set -euo pipefail
build=$1
src=$2
shift 2
db="$build/compile_commands.json"
[[ -f $db ]] || { echo "no $db (configure with CMAKE_EXPORT_COMPILE_COMMANDS)"; exit 1; }
status=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for file in "$@"; do
  path="$src/$file"
  # The "command" line just before this file's "file" line.
  cmd=$(grep -B1 "\"file\": \"$path\"" "$db" | sed -n 's/^ *"command": "\(.*\)",$/\1/p' | head -1)
  dir=$(grep -B2 "\"file\": \"$path\"" "$db" | sed -n 's/^ *"directory": "\(.*\)",$/\1/p' | head -1)
  [[ -n $cmd ]] || { echo "$file: not in $db"; status=1; continue; }
  # Same flags, output to a scratch object, vectoriser report to a file.
  cmd=$(sed -E "s# -o [^ ]+ # -o $tmp/out.o #" <<< "$cmd")
  (cd "$dir" && eval "$cmd -fopt-info-vec-all=$tmp/report.txt") || { echo "$file: compile failed"; status=1; continue; }
  # Loops to check: the line after each `#pragma omp simd` in the file and
  # in the engine-internal headers it includes.
  for unit in "$path" $(sed -n 's/^#include "\(.*\.hpp\)"/\1/p' "$path"); do
    [[ $unit == /* ]] || unit="$src/engine/src/$unit"
    [[ -f $unit ]] || continue
    while read -r line; do
      # GCC reports a loop at the pragma, the for, or the first body line.
      near="^$unit:($line|$((line + 1))|$((line + 2))):[0-9]+: "
      hits=$(grep -cE "${near}optimized: loop vectorized" "$tmp/report.txt" || true)
      misses=$(grep -cE "${near}missed: couldn't vectorize loop" "$tmp/report.txt" || true)
      rel=${unit#"$src"/}
      # A header's loop that this file does not instantiate has no report.
      [[ $unit != "$path" && $hits -eq 0 && $misses -eq 0 ]] && continue
      if [[ $hits -eq 0 || $misses -gt 0 ]]; then
        echo "FAIL $rel:$line: vectorised $hits times, left scalar $misses times"
        grep -E "${near}missed: not vectorized" "$tmp/report.txt" | sort -u | head -3 || true
        status=1
      else
        echo "ok   $rel:$line: vectorised ($hits reports)"
      fi
    done < <(grep -n '^ *#pragma omp simd' "$unit" | cut -d: -f1)
  done
done
exit $status
