#!/usr/bin/env bash
# The study engine on this machine (Snakemake, --cores): four seeds run and aggregate
# (the aggregate recomputed from the runs), a run equals the app's own run of its scene,
# a second call runs nothing, a failing run is reported while the other is kept, a study
# killed with SIGKILL refuses to start until --resume and then continues its run from the
# checkpoint to the same rows as an uninterrupted run, bad study files get file:line.
# Usage: local.sh DEM_BIAXIAL DEM_ANALYZE WORKDIR
set -euo pipefail
app=$1 analyzer=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
study() { /usr/bin/python3 "$root/study/study.py" "$@" --app "$app" --analyzer "$analyzer" -q; }
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"

# 1. Four seeds.
study "$here/seeds.toml" --out "$work/seeds" --cores 2 2> "$work/seeds.err" || { cat "$work/seeds.err"; fail "seeds study"; }
/usr/bin/python3 "$here/check_aggregate.py" "$work/seeds" 4
grep -q 'sample.seed = 3' "$work/seeds/scenes/seed3.toml" || fail "scene of seed 3"
"$app" "$work/seeds/scenes/seed3.toml" -o "$work/direct3" --threads 1 --no-figures > /dev/null 2>&1
cmp "$work/direct3/timeseries.csv" "$work/seeds/runs/seed3/timeseries.csv" || fail "the study's run differs from the app's"
echo "ok: 4 seeds, aggregate, run = the app's run"

# 2. Again: nothing runs, nothing in runs/ changes.
touch "$work/marker"; sleep 0.05
study "$here/seeds.toml" --out "$work/seeds" --cores 2 2> /dev/null || fail "second call"
[ -z "$(find "$work/seeds/runs" -newer "$work/marker")" ] || fail "a second call touched finished runs"
echo "ok: finished runs skipped"

# 3. A run that blows up: reported with its log, the other kept, exit status 1.
rc=0; study "$here/unstable.toml" --out "$work/unstable" 2> "$work/unstable.err" || rc=$?
[ "$rc" = 1 ] || { cat "$work/unstable.err"; fail "a failed run: exit $rc, expected 1"; }
grep -q "run unstable did not finish" "$work/unstable.err" || fail "failed run not named"
grep -q "numerical instability" "$work/unstable.err" || fail "failed run's log not shown"
[ -f "$work/unstable/runs/stable/summary.json" ] || fail "the stable run is gone"
grep -q '^stable,.*,done,' "$work/unstable/study.csv" && grep -q '^unstable,.*,failed' "$work/unstable/study.csv" ||
  fail "study.csv status column"
echo "ok: failed run reported, the other kept"

# 4. Killed with SIGKILL mid-run, refused while locked, resumed from the checkpoint.
setsid /usr/bin/python3 "$root/study/study.py" "$here/long.toml" --out "$work/long" --cores 1 \
  --app "$app" --analyzer "$analyzer" -q 2> /dev/null &
pid=$!
ck=$work/long/runs/slow/checkpoint.bin
for _ in $(seq 2000); do [ -f "$ck" ] && break; sleep 0.01; done
[ -f "$ck" ] || fail "no checkpoint appeared"
kill -9 -- "-$pid"; wait "$pid" 2> /dev/null || true
[ ! -f "$work/long/runs/slow/summary.json" ] || fail "the run ended before the kill: make tests/study/long.toml longer"
rc=0; study "$here/long.toml" --out "$work/long" --cores 1 2> "$work/locked.err" || rc=$?
[ "$rc" != 0 ] && grep -q -- "--resume" "$work/locked.err" || fail "a killed study restarted without --resume (exit $rc)"
study "$here/long.toml" --out "$work/long" --cores 1 --resume 2> "$work/resume.err" || { cat "$work/resume.err"; fail "resume"; }
grep -q "resuming from" "$work/long/logs/slow.log" || fail "the run started afresh instead of resuming"
"$app" "$work/long/scenes/slow.toml" -o "$work/direct_slow" --threads 1 --no-figures > /dev/null 2>&1
cmp "$work/direct_slow/timeseries.csv" "$work/long/runs/slow/timeseries.csv" || fail "resumed run differs from an uninterrupted one"
echo "ok: killed, locked, resumed to the uninterrupted rows"

# 5. Bad study files: file:line: key: why, exit 2, no study folder.
bad() {  # bad NAME EXPECTED_MESSAGE: the study text on stdin
  cat > "$work/$1.toml"
  rc=0; study "$work/$1.toml" --out "$work/bad_$1" 2> "$work/$1.err" || rc=$?
  [ "$rc" = 2 ] || fail "$1: exit $rc, expected 2"
  grep -qF "$2" "$work/$1.err" || { cat "$work/$1.err"; fail "$1: message lacks '$2'"; }
  [ ! -e "$work/bad_$1" ] || fail "$1: wrote a study folder"
}
printf '[study]\nscene = "%s"\nthread = 2\n' "$here/small.toml" | bad unknown_key "unknown_key.toml:3: thread: unknown key"
printf '[study]\nscene = "%s"\n\n[[sweep]]\n"stage.nope.mu" = [0.1]\n' "$here/small.toml" |
  bad no_stage "no_stage.toml:5: stage.nope.mu: the scene has no stage named 'nope'"
printf '[study]\nscene = "%s"\n\n[[sweep]]\n"sample.seed" = [1, 2]\n"contact.kappa" = [1000]\n' "$here/small.toml" |
  bad lengths "lengths.toml:6: contact.kappa: 1 values, but the other keys of this [[sweep]] have 2"
printf '[study]\nscene = "%s"\n\n[[sweep]]\n"contact.kappa" = [-5]\n' "$here/small.toml" |
  bad refused "refused.toml:4: sweep: run kappa-5 makes a scene the app refuses: error: kappa-5.toml:"
printf '[study]\nscene = "%s"\nthreads = "2"\n' "$here/small.toml" | bad type "type.toml:3: threads: expected int, got str"
echo "ok: bad study files refused"
