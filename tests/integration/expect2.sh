#!/usr/bin/env bash
# Shared by the integration scripts that check bad input: fail, and expect2 (exit status 2
# and a message naming what it must). Sourced, not run.
fail() { echo "FAIL: $*"; exit 1; }
expect2() {  # expect2 TEXT cmd...: exit status 2 and TEXT in the message
  local text=$1; shift
  msg=$("$@" 2>&1); rc=$?
  [ "$rc" -eq 2 ] || fail "exit status $rc (expected 2) for: $* -- $msg"
  echo "$msg" | grep -qF -- "$text" || fail "message does not name $text: $msg"
  echo "ok: $msg"
}
