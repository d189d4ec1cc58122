#!/usr/bin/env bash
# Interrupted runs lose nothing: a run killed with SIGKILL during loading, and one
# stopped with SIGTERM during compression, resumed with --resume (the latter on another
# thread count), write a timeseries.csv and snapshots identical (byte for byte) to the
# uninterrupted run's, as does the same run on one thread instead of two. The same holds
# with the velocity Verlet integrator (a shorter loading from the Gear run's isotropic
# state, killed during loading). A corrupted or truncated checkpoint is refused (exit 2) and leaves the
# folder as it was.
#   resume.sh DEM_BIAXIAL WORKDIR
set -euo pipefail
exe=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
cat > scene.toml <<'TOML'
[sample]
n = 400
[shake]
time = 5
[compress]
stress_tolerance = 1e-2
ke_ratio = 1e-4
unbalanced = 1e-2
[biaxial]
inertial_number = 1e-3
final_strain = 0.01
output_strain = 1e-4
snapshots = [0.004, 0.008]
[output]
checkpoint_steps = 100
TOML
export OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
fail() { echo "FAIL: $*" >&2; exit 1; }
rows() { local n; n=$(grep -c "^$2," "$1/timeseries.csv" 2>/dev/null) || true; echo "${n:-0}"; }
# same_results DIR [REFERENCE (default full)]
same_results() {
  local ref=${2:-full}
  cmp "$ref/timeseries.csv" "$1/timeseries.csv" || fail "$1: timeseries.csv differs from the uninterrupted run"
  for f in "$ref"/state/*/particles.csv "$ref"/state/*/contacts.csv; do
    cmp "$f" "$1/${f#$ref/}" || fail "$1: ${f#$ref/} differs"
  done
  echo "$1: timeseries.csv and $(ls "$ref/state" | wc -l) snapshots identical to the uninterrupted run"
}
# Starts a run in the background and waits until `rows DIR STAGE` reaches N.
#   start_and_wait DIR STAGE N [SCENE (default scene.toml)]
start_and_wait() {
  local dir=$1 stage=$2 n=$3 scene=${4:-scene.toml}
  "$exe" "$scene" -o "$dir" --threads 2 --no-figures 2> "$dir.log" &
  pid=$!
  for _ in $(seq 1 6000); do
    [ "$(rows "$dir" "$stage")" -ge "$n" ] && return 0
    kill -0 "$pid" 2>/dev/null || fail "$dir: the run ended before it could be interrupted"
    sleep 0.02
  done
  fail "$dir: no $stage rows after two minutes"
}

"$exe" scene.toml -o full --threads 2 --no-figures 2> full.log
total=$(rows full biaxial)
"$exe" scene.toml -o one --threads 1 --no-figures 2> one.log
same_results one

# 1. SIGKILL in the middle of loading: no chance to clean up.
start_and_wait killed biaxial 30
kill -KILL "$pid"; wait "$pid" 2>/dev/null || true
echo "killed: SIGKILL with $(rows killed biaxial) of $total loading rows written"
"$exe" --resume killed --threads 2 --no-figures 2> killed-resume.log || fail "resume after SIGKILL: $(tail -n 3 killed-resume.log)"
grep -q "resuming at step" killed-resume.log || fail "no resume message"
same_results killed

# 2. SIGTERM during compression: checkpoint, exit 128 + 15, a message saying how to resume.
start_and_wait stopped compress 1
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" -eq 143 ] || fail "SIGTERM: exit status $rc, expected 143"
grep -q "resume with: dem-biaxial --resume stopped" stopped.log || fail "SIGTERM: no resume hint in: $(tail -n 2 stopped.log)"
echo "stopped: $(tail -n 1 stopped.log)"
"$exe" --resume stopped --threads 1 --no-figures 2> stopped-resume.log || fail "resume after SIGTERM: $(tail -n 3 stopped-resume.log)"
same_results stopped

# 2b. The velocity Verlet integrator, killed with SIGKILL during loading. To keep it
# short it starts from the Gear run's isotropic state ([start] from_state: no shaking
# or compression) and loads to half the strain, with checkpoints every 50 steps. Its
# run differs from Gear's (so the integrator key took effect), and the resumed run
# repeats it byte for byte.
sed -e 's/^final_strain = .*/final_strain = 0.005/' -e 's/^snapshots = .*/snapshots = [0.004]/' \
    -e 's/^checkpoint_steps = .*/checkpoint_steps = 50/' scene.toml > verlet.toml
printf '[numerics]\nintegrator = "verlet"\n[start]\nfrom_state = "full/state/iso"\n' >> verlet.toml
"$exe" verlet.toml -o verlet-full --threads 2 --no-figures 2> verlet-full.log
grep -Eq '"integrator" *: *"verlet"' verlet-full/summary.json || fail "verlet: summary.json does not name the integrator"
vtotal=$(rows verlet-full biaxial)
[ "$vtotal" -ge 40 ] || fail "verlet: only $vtotal loading rows"
grep -m "$((vtotal / 2))" "^biaxial," full/timeseries.csv > gear-head.csv
grep -m "$((vtotal / 2))" "^biaxial," verlet-full/timeseries.csv > verlet-head.csv
cmp -s gear-head.csv verlet-head.csv && fail "verlet: the same loading rows as the Gear run (integrator ignored?)"
start_and_wait verlet-killed biaxial $((vtotal / 2)) verlet.toml
kill -KILL "$pid"; wait "$pid" 2>/dev/null || true
echo "verlet-killed: SIGKILL with $(rows verlet-killed biaxial) of $vtotal loading rows written"
"$exe" --resume verlet-killed --threads 2 --no-figures 2> verlet-resume.log || fail "verlet resume: $(tail -n 3 verlet-resume.log)"
grep -q "resuming at step" verlet-resume.log || fail "verlet: no resume message"
same_results verlet-killed verlet-full

# 3. Damaged checkpoints are refused and change nothing.
cp killed/checkpoint.bin good.bin
cp killed/timeseries.csv before.csv
size=$(stat -c %s good.bin)
for damage in truncate flip; do
  if [ $damage = truncate ]; then head -c $((size / 2)) good.bin > killed/checkpoint.bin
  else python3 -c "import sys; b = bytearray(open('good.bin','rb').read()); b[len(b)//2] ^= 4; open('killed/checkpoint.bin','wb').write(b)"
  fi
  rc=0; "$exe" --resume killed --threads 2 --no-figures 2> damaged.log || rc=$?
  [ "$rc" -eq 2 ] || fail "$damage: exit status $rc, expected 2"
  grep -Eq "truncated|checksum" damaged.log || fail "$damage: unclear message: $(cat damaged.log)"
  cmp before.csv killed/timeseries.csv || fail "$damage: timeseries.csv was modified"
  echo "$damage: refused: $(tail -n 1 damaged.log)"
done
echo PASS
