#!/bin/sh
# Render the study's report.html in headless Chromium and check that the
# page's script ran: the animation sets data-anim-ready="1" on <svg id="anim">
# after drawing its first frame.  Exit 77 (CTest skip) without chromium.
report="$1"
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "chromium not installed: skipped"
  exit 77
fi
[ -f "$report" ] || { echo "no $report"; exit 1; }
profile=$(mktemp -d)
out=$(mktemp)
trap 'rm -rf "$profile" "$out"' EXIT
timeout 60 "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$profile" --dump-dom "file://$(realpath "$report")" >"$out" 2>/dev/null
grep -q 'data-anim-ready="1"' "$out" || { echo "animation did not start"; head -c 400 "$out"; exit 1; }
grep -q 'id="anim-status">running' "$out" || { echo "status not set"; exit 1; }
n=$(grep -o '<img ' "$out" | wc -l)
[ "$n" -ge 8 ] || { echo "only $n images in the rendered page"; exit 1; }
echo "report rendered: animation running, $n figures"
