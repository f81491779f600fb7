#!/usr/bin/env bash
# Test scripts under `set -o pipefail` must not pipe into `grep -q`: grep exits at its first
# match, the writer's next write() dies of SIGPIPE, and pipefail turns a found match into a
# failure (the foam_case_runs.sh flake: a field the VTU held reported missing). Here-strings
# (grep -q PATTERN <<<"$text") have no writer to kill. Fails naming each offending line.
# Usage: no_pipe_into_grep_q.sh SOURCE_DIR
set -u
src=$1
status=0
for f in "$src"/tests/integration/*.sh "$src"/scripts/test.sh "$src"/scripts/sanitize.sh "$src"/scripts/fuzz.sh; do
  grep -q "pipefail" "$f" || continue
  while IFS= read -r hit; do
    echo "FAIL: $f:$hit: a pipe into grep -q under pipefail (use grep -q ... <<<\"\$text\")"
    status=1
  done < <(grep -nE '(^|[^|])\|[[:space:]]*grep[[:space:]]+(-[A-Za-z]*q|--quiet)' "$f" | grep -v '^[0-9]*:[[:space:]]*#')
done
[ $status -eq 0 ] && echo "ok: no pipe into grep -q under pipefail"
exit $status
