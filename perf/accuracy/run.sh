#!/usr/bin/env bash
# Speed against accuracy study: builds the double (openmp), single (float) and mixed
# precision apps if they are missing, then runs perf/accuracy/study.py, which prepares one
# isotropic sample, runs the grid of numerical choices (resuming: complete runs are
# kept), and writes docs/accuracy.md and docs/accuracy/*.png. Arguments go to study.py
# (--help lists them; --report-only redoes the tables and figures from existing runs).
set -euo pipefail
cd "$(dirname "$0")/../.."
for preset in openmp float mixed; do
  # (the test command builds only the float trajectory tool there: ask for the app)
  [ -x "build/$preset/app/dem-biaxial" ] || bash scripts/build "$preset" -DDEM_BUILD_APP=ON
done
exec /usr/bin/python3 perf/accuracy/study.py "$@"
