#!/usr/bin/env bash
# Loads an HTML page in headless Chromium and checks that every image decoded
# (naturalWidth > 0), from the counts the report's load script writes into the DOM.
# Usage: browser_images.sh PAGE [EXPECTED_COUNT]   (exit 0 all loaded, 1 otherwise)
set -uo pipefail
page=$(readlink -f "$1")
want=${2:-}
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
dom=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$profile" --virtual-time-budget=10000 --dump-dom "file://$page" 2>/dev/null)
check=$(grep -o '<span id="image-check"[^>]*>' <<<"$dom")
loaded=$(sed -n 's/.*data-loaded="\([0-9]*\)".*/\1/p' <<<"$check")
total=$(sed -n 's/.*data-total="\([0-9]*\)".*/\1/p' <<<"$check")
echo "chromium: ${loaded:-?} of ${total:-?} images loaded${want:+ (expected $want)} in $page"
[ -n "$loaded" ] || { echo "FAIL: the page's load script did not run"; exit 1; }
[ -z "$want" ] || [ "$total" -eq "$want" ] || { echo "FAIL: $total images, expected $want"; exit 1; }
[ "$total" -gt 0 ] && [ "$loaded" -eq "$total" ] || { echo "FAIL: $loaded of $total images loaded"; exit 1; }
