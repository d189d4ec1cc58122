#!/usr/bin/env bash
# Builds LAMMPS the way a performance-minded user would, for compare.sh: Debian's own
# lammps source package (the version of the generic /usr/bin/lmp, Debian 12: 20220106,
# "29 Sep 2021 - Update 2"), fetched with `apt-get source lammps`, compiled with
# -O3 -march=native, MPI, OpenMP threads and only the GRANULAR and OPENMP packages.
#
#   bash perf/peers/lammps/build_native.sh      # prints the path of the lmp binary
#
# Cached in ${DEM_CACHE:-~/.cache/dem2d}/lammps-<version>-native (bin/lmp); a second
# call only checks the stamp and prints the path. The install is complete only when its
# stamp (.complete) exists, written last; a prefix without it is removed and rebuilt.
# Needs no changes to /etc/apt: the deb-src entries are derived from this machine's apt
# sources into a private apt directory (as scripts/setup does for trilinos). Installs
# cmake, g++, make, dpkg-dev, libopenmpi-dev and openmpi-bin with apt-get if missing
# (sudo when not root). About 10-20 min on 2 cores. Logs to stderr and to
# $DEM_CACHE/lammps-src/*.log; stdout is only the binary's path.
set -euo pipefail
CACHE=${DEM_CACHE:-$HOME/.cache/dem2d}
work=$CACHE/lammps-src
mkdir -p "$work"
log() { echo "[lammps-native] $*" >&2; }
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo

# The upstream version of the lammps package apt knows (e.g. 20220106 of
# 20220106.git7586adbb6a+ds1-2+b2); without apt lists, the newest finished build.
ver=$(apt-cache show --no-all-versions lammps 2>/dev/null | sed -n 's/^Version: \([0-9]*:\)\{0,1\}\([0-9]*\).*/\2/p' | head -n1)
if [ -z "$ver" ]; then
  ver=$(ls -d "$CACHE"/lammps-*-native/.complete 2>/dev/null | sed 's|.*/lammps-\([0-9]*\)-native/.complete|\1|' | sort -n | tail -n1)
  [ -n "$ver" ] || { log "apt knows no lammps package and no cached build exists"; exit 1; }
fi
PREFIX=$CACHE/lammps-$ver-native
LMP=$PREFIX/bin/lmp
if [ -f "$PREFIX/.complete" ] && [ -x "$LMP" ]; then echo "$LMP"; exit 0; fi

# One build at a time (a second caller waits, then finds the stamp).
exec 9>"$CACHE/lammps-native.lock"
flock 9
if [ -f "$PREFIX/.complete" ] && [ -x "$LMP" ]; then echo "$LMP"; exit 0; fi
t0=$(date +%s)
log "building LAMMPS $ver (native, MPI + OpenMP, GRANULAR OPENMP) into $PREFIX (once, 10-20 min on 2 cores)"

# --- build dependencies ---------------------------------------------------------------
missing=()
for p in cmake g++ make dpkg-dev libopenmpi-dev openmpi-bin; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  log "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  { $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" \
      || { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; }; } \
    >"$work/apt.log" 2>&1 || { tail -n 30 "$work/apt.log" >&2; log "apt-get install failed"; exit 1; }
fi

# --- source: apt-get source lammps, through a private apt dir with derived deb-src -----
src=$(ls -d "$work"/lammps-"$ver"*/cmake 2>/dev/null | head -n1 || true)
if [ -z "$src" ]; then
  mkdir -p "$work/apt/sources.list.d" "$work/apt/lists/partial"
  rm -f "$work"/apt/sources.list.d/*
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    sed -e 's/^Types:.*/Types: deb-src/' "$f" > "$work/apt/sources.list.d/$(basename "$f")"
  done
  if [ -f /etc/apt/sources.list ]; then
    grep -E '^deb ' /etc/apt/sources.list | sed 's/^deb /deb-src /' > "$work/apt/sources.list.d/derived.list" || true
  fi
  APTOPT=(-o "Dir::Etc::sourceparts=$work/apt/sources.list.d" -o "Dir::Etc::sourcelist=/dev/null"
          -o "Dir::State::Lists=$work/apt/lists" -o "APT::Sandbox::User=root")
  log "apt-get source lammps (private deb-src list in $work/apt)"
  apt-get "${APTOPT[@]}" update -qq >"$work/source.log" 2>&1 || { tail -n 20 "$work/source.log" >&2; exit 1; }
  # Extracts the upstream tarball and applies Debian's patches (dpkg-source -x).
  (cd "$work" && apt-get "${APTOPT[@]}" source -qq lammps) >>"$work/source.log" 2>&1 \
    || { tail -n 20 "$work/source.log" >&2; log "apt-get source lammps failed"; exit 1; }
  src=$(ls -d "$work"/lammps-"$ver"*/cmake 2>/dev/null | head -n1 || true)
  [ -n "$src" ] || { log "no lammps-$ver*/cmake in $work after apt-get source"; exit 1; }
fi
log "source: $(dirname "$src")"

# --- configure, build, install ---------------------------------------------------------
# Only GRANULAR and OPENMP (every other PKG_ is off by default in this version); no
# optional image/compression/FFT libraries (the latter are KSPACE-only), no tools.
bld=$work/build
rm -rf "$bld" "$PREFIX"
gen=(); command -v ninja >/dev/null && gen=(-G Ninja)
cmake -S "$src" -B "$bld" ${gen[@]+"${gen[@]}"} \
  -D CMAKE_BUILD_TYPE=Release -D CMAKE_CXX_FLAGS_RELEASE="-O3 -march=native -DNDEBUG" \
  -D CMAKE_INSTALL_PREFIX="$PREFIX" \
  -D BUILD_MPI=on -D BUILD_OMP=on -D PKG_GRANULAR=on -D PKG_OPENMP=on \
  -D BUILD_SHARED_LIBS=off -D BUILD_TOOLS=off -D BUILD_LAMMPS_SHELL=off -D BUILD_DOC=off \
  -D WITH_JPEG=off -D WITH_PNG=off -D WITH_GZIP=off -D WITH_FFMPEG=off \
  -D ENABLE_TESTING=off >"$work/configure.log" 2>&1 \
  || { tail -n 30 "$work/configure.log" >&2; log "cmake configure failed (log: $work/configure.log)"; exit 1; }
log "configured (log: $work/configure.log); compiling with -j 2 (log: $work/build.log)"
cmake --build "$bld" -j 2 >"$work/build.log" 2>&1 \
  || { tail -n 30 "$work/build.log" >&2; log "build failed (log: $work/build.log)"; exit 1; }
cmake --install "$bld" >"$work/install.log" 2>&1 \
  || { tail -n 30 "$work/install.log" >&2; log "install failed"; exit 1; }
[ -x "$LMP" ] || { log "no $LMP after install"; exit 1; }

# --- checks: the packages and the omp pair style are in the binary -----------------------
help=$(OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "$LMP" -h 2>&1) \
  || { echo "$help" | tail -n 20 >&2; log "$LMP -h failed"; exit 1; }
pkgs=$(echo "$help" | sed -n '/^Installed packages:/,/^List of individual style options/p')
pairs=$(echo "$help" | sed -n '/^\* Pair styles:/,/^\* Bond styles:/p')
for p in GRANULAR OPENMP; do
  echo "$pkgs" | grep -qw "$p" || { echo "$pkgs" >&2; log "$LMP -h does not list $p among its installed packages"; exit 1; }
done
for s in gran/hooke/history gran/hooke/history/omp; do
  echo "$pairs" | grep -qE "(^|[[:space:]])$s([[:space:]]|$)" \
    || { log "$LMP -h does not list pair style $s"; exit 1; }
done
cp "$work/configure.log" "$PREFIX/configure.log"
echo "$(dirname "$src")" > "$PREFIX/source"
touch "$PREFIX/.complete"
rm -rf "$bld"
log "built in $(( ($(date +%s) - t0) / 60 )) min $(( ($(date +%s) - t0) % 60 )) s: $LMP (packages: $(echo "$pkgs" | sed '1d;$d' | xargs))"
echo "$LMP"
