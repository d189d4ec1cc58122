#!/usr/bin/env bash
# The app over MPI ranks (ctest, DEM_MPI builds): usage app_runs.sh MPIRUN DEM_BIAXIAL SCENE OUT CHECK
#   quick        the scene on 1, 2 and 4 ranks: the same physics within the seed-to-seed scatter
#   kill_resume  SIGKILL on 2 ranks after a checkpoint; resumed on 1 and on 4 ranks, both finish
#                with the physics of the uninterrupted run within the scatter
#   failure      one of 2 ranks killed: mpirun stops every rank with a message, no hang;
#                a bad scene: every rank exits 2 with one file:line message
set -uo pipefail
mpirun=$1 exe=$2 scene=$3 out=$4 check=$5
rm -rf "$out"; mkdir -p "$out"
run() { local np=$1; shift; $mpirun "$np" "$exe" "$@" --threads 1 --no-figures; }
fail() { echo "FAIL: $*" >&2; exit 1; }

# Seed-to-seed standard deviations of the quick scene (scenes/quick.toml with seed = 1..5,
# one process each, d433db7's binary): peak q 0.101, residual q 0.122, final e 0.0030,
# final z 0.024, isotropic e 0.0013, isotropic z 0.021. Two runs that differ in round-off
# only are two draws of the same distribution: their difference has sd sqrt(2) sigma, and
# 3 of those (4.2 sigma) is the bound.
same_physics() {  # reference run folder, other run folder
  /usr/bin/python3 - "$1" "$2" <<'PY' || exit 1
import json, math, sys
a, b = (json.load(open(d + "/summary.json")) for d in sys.argv[1:3])
sigma = {("peak", "q_over_s0"): 0.101, ("residual", "q_over_s0"): 0.122, ("final", "e"): 0.0030,
         ("final", "z"): 0.024, ("iso", "e"): 0.0013, ("iso", "z"): 0.021}
bad = []
for (sec, key), s in sigma.items():
    d = abs(a[sec][key] - b[sec][key])
    print(f"{sys.argv[2]}: {sec}.{key} {b[sec][key]:.4f} vs {a[sec][key]:.4f}: {d / s:.2f} sigma")
    if d > 3 * math.sqrt(2) * s: bad.append(f"{sec}.{key}")
if a["particles"] != b["particles"]: bad.append("particles")
sys.exit(f"beyond the seed-to-seed scatter: {bad}" if bad else 0)
PY
}

case "$check" in
quick)
  for np in 1 2 4; do
    run "$np" "$scene" -o "$out/np$np" > "$out/np$np.log" 2>&1 || { tail -n 20 "$out/np$np.log"; fail "$np ranks"; }
    grep -q '"ranks" : '"$np" "$out/np$np/summary.json" || fail "summary.json of $np ranks does not say $np ranks"
  done
  # The same files, one writer: the 4-rank folder has what the 1-rank one has.
  diff <(cd "$out/np1" && find . -type f | sort) <(cd "$out/np4" && find . -type f | sort) || fail "different files"
  [ "$(wc -l < "$out/np4/timeseries.csv")" -gt 100 ] || fail "4-rank timeseries.csv is short"
  same_physics "$out/np1" "$out/np2" && same_physics "$out/np1" "$out/np4" || fail "physics"
  ;;
kill_resume)
  # A checkpoint every 20,000 steps; killed (SIGKILL, every rank) once the first is there.
  { cat "$scene"; printf '\n[output]\ncheckpoint_steps = 20000\n'; } > "$out/scene.toml"
  run 1 "$out/scene.toml" -o "$out/whole" > "$out/whole.log" 2>&1 || fail "uninterrupted run"
  run 2 "$out/scene.toml" -o "$out/killed" > "$out/killed.log" 2>&1 &
  job=$!
  for _ in $(seq 600); do [ -f "$out/killed/checkpoint.bin" ] && break; sleep 0.1; done
  [ -f "$out/killed/checkpoint.bin" ] || fail "no checkpoint after 60 s"
  sleep 1
  pkill -KILL -f "^$exe $out/scene.toml -o $out/killed" || fail "nothing to kill: the run ended too soon"
  wait $job && fail "the killed run exited 0"
  [ -f "$out/killed/summary.json" ] && fail "the killed run wrote summary.json"
  for np in 1 4; do
    cp -r "$out/killed" "$out/resumed$np"
    run "$np" --resume "$out/resumed$np" > "$out/resumed$np.log" 2>&1 || { tail -n 20 "$out/resumed$np.log"; fail "resume on $np"; }
    grep -q "resuming at step" "$out/resumed$np/run.log" || fail "no resume in the log of $np ranks"
    same_physics "$out/whole" "$out/resumed$np" || fail "resumed on $np ranks"
  done
  ;;
failure)
  run 2 "$scene" -o "$out/victim" > "$out/victim.log" 2>&1 &
  job=$!
  for _ in $(seq 300); do [ "$(pgrep -c -f "^$exe $scene -o $out/victim")" -ge 2 ] && break; sleep 0.1; done
  sleep 2
  victim=$(pgrep -n -f "^$exe $scene -o $out/victim") || fail "no rank to kill"
  kill -KILL "$victim"
  start=$SECONDS
  while kill -0 $job 2>/dev/null; do
    [ $((SECONDS - start)) -gt 60 ] && { pkill -KILL -f "^$exe $scene -o $out/victim"; fail "still running 60 s after a rank died (hang)"; }
    sleep 0.2
  done
  wait $job && fail "mpirun exited 0 after a rank was killed"
  pgrep -f "^$exe $scene -o $out/victim" && fail "ranks left running"
  grep -qi "signal 9\|killed" "$out/victim.log" || { cat "$out/victim.log"; fail "no message naming the killed rank"; }
  # A scene with an unknown key: every rank refuses it alike, rank 0 says where.
  { cat "$scene"; printf '\n[output]\nno_such_key = 1\n'; } > "$out/bad.toml"
  run 2 "$out/bad.toml" -o "$out/bad" > "$out/bad.log" 2>&1
  rc=$?
  [ $rc -ne 0 ] || fail "a bad scene exited 0"
  [ "$(grep -c "bad.toml:[0-9]*: .*no_such_key" "$out/bad.log")" -eq 1 ] || { cat "$out/bad.log"; fail "not one file:line message"; }
  [ -e "$out/bad" ] && fail "a bad scene created its output folder"
  ;;
*) fail "unknown check $check" ;;
esac
echo "ok: $check"
