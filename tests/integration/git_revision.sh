#!/usr/bin/env bash
# The provenance run.json and metrics.json carry (mpapic::git_revision, from
# cmake/git_revision.cmake at every build) is the commit the binary was built from: the
# source tree's HEAD, not the one the build directory was configured at.
# Usage: git_revision.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1 source=$2
head=$(git -C "$source" rev-parse --short=12 HEAD 2>/dev/null) || { echo "not a git checkout: nothing to compare"; exit 0; }
version=$("$mpapic" --version)
case "$version" in
  *"($head)"* | *"($head-dirty)"*) echo "ok: $version names HEAD $head" ;;
  *) echo "FAIL: mpapic --version says '$version', HEAD is $head"; exit 1 ;;
esac
