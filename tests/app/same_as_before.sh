#!/bin/bash
# The stage form reproduces the code before stages: tests/app/reference/small.toml, the
# 64-disk scene of small_before_stages.toml written as stages, must give every row of
# small_before_stages.csv (made by 882a611, the last commit with the fixed protocol)
# byte for byte. Since then the file's comment line is gone (the header is the first
# line) and two last columns, gamma and epsv_area, were added; both are dropped before
# comparing, and the reference's s12 (column 9) changes sign: s12 is now positive when
# it resists positive gamma (docs/scene.md), the opposite of the compression-positive
# Sigma12 that 882a611 wrote. The equilibrium test's kinetic energy is now that of the
# load-bearing disks (rattlers left out, docs/scene.md), a weaker test that the
# compression meets at an earlier check: the rows are compared up to the end of the
# first stage that ends on equilibrium (every row of shaking and compression before it),
# and that end must come no later than the former one.
# Usage: same_as_before.sh DEM_BIAXIAL WORKDIR
set -euo pipefail
exe=$1 work=$2 ref=$(dirname "$0")/reference
rm -rf "$work" && mkdir -p "$work"
"$exe" "$ref/small.toml" -o "$work/run" --no-figures > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
grep -v '^#' "$ref/small_before_stages.csv" |
  awk -F, 'BEGIN { OFS = "," } NR > 1 { if ($9 ~ /^-/) $9 = substr($9, 2); else if ($9 != "0") $9 = "-" $9 } { print }' \
  > "$work/before.csv"
sed 's/,[^,]*,[^,]*$//' "$work/run/timeseries.csv" > "$work/now.csv"
head -1 "$work/run/timeseries.csv" | grep -q ',gamma,epsv_area$' || { echo "last columns are not gamma,epsv_area"; exit 1; }
# The compression's end step in each (the step of its last row).
end_now=$(awk -F, 'NR > 2 && $1 != prev && prev == "compress" { print step; exit } { prev = $1; step = $2 }' "$work/now.csv")
end_before=$(awk -F, 'NR > 2 && $1 != prev && prev == "compress" { print step; exit } { prev = $1; step = $2 }' "$work/before.csv")
[ -n "$end_now" ] && [ -n "$end_before" ] || { echo "no compression stage end found"; exit 1; }
(( end_now <= end_before )) || { echo "the compression ends at step $end_now, after the former $end_before"; exit 1; }
awk -F, -v s="$end_now" 'NR == 1 || $2 < s' "$work/before.csv" > "$work/before_part.csv"
awk -F, -v s="$end_now" 'NR == 1 || $2 < s' "$work/now.csv" > "$work/now_part.csv"
if ! cmp "$work/before_part.csv" "$work/now_part.csv"; then
  diff "$work/before_part.csv" "$work/now_part.csv" | head -20
  exit 1
fi
echo "identical: $(($(wc -l < "$work/now_part.csv") - 1)) rows before the compression's end (step $end_now; formerly $end_before)"
