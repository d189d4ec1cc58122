#!/usr/bin/env bash
# A replay without inputs must fail: no arguments, an empty corpus folder, a missing
# folder. Each must exit with status 1 and say why (not pass, and not crash).
#   replay_refuses.sh REPLAY_EXE EMPTY_DIR
set -u
exe=$1 empty=$2
mkdir -p "$empty"
[ -z "$(ls -A "$empty")" ] || { echo "FAIL: $empty is not empty"; exit 1; }
check() {
  local what=$1; shift
  local out rc=0
  out=$("$exe" "$@" 2>&1) || rc=$?
  [ "$rc" -eq 1 ] || { echo "FAIL: $what: exit status $rc, expected 1: $out"; exit 1; }
  case $out in
    *"no inputs"*|*"no such corpus"*) echo "$what: refused: $out" ;;
    *) echo "FAIL: $what: unclear message: $out"; exit 1 ;;
  esac
}
check "no arguments"
check "empty folder" "$empty"
check "missing folder" "$empty/missing"
echo PASS
