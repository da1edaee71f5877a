#!/usr/bin/env bash
# Renders a report page in headless Chromium with the network cut off (every host name resolves
# to nothing, no proxy reachable) and writes a full-page screenshot, to show that the page is
# self-contained. Usage: render_check.sh INDEX.html SCREENSHOT.png [WIDTH [HEIGHT]]
# Exits non-zero when Chromium is missing, fails, or writes no screenshot.
set -euo pipefail
html=$1
png=$2
width=${3:-1280}
height=${4:-6000}
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "render_check: chromium is not installed (Debian package chromium)" >&2
  exit 2
fi
[ -f "$html" ] || { echo "render_check: no such file: $html" >&2; exit 2; }
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
rm -f "$png"
# --no-sandbox: CI runs as root, where Chromium refuses its sandbox.
"$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run \
  --user-data-dir="$profile" --host-resolver-rules="MAP * ~NOTFOUND" \
  --proxy-server="127.0.0.1:9" --virtual-time-budget=5000 \
  --window-size="${width},${height}" --screenshot="$png" \
  "file://$(realpath "$html")" >"$profile/log" 2>&1 || {
  echo "render_check: chromium failed:" >&2
  tail -n 20 "$profile/log" >&2
  exit 1
}
[ -s "$png" ] || { echo "render_check: chromium wrote no screenshot" >&2; exit 1; }
echo "render_check: wrote $png ($(stat -c %s "$png") bytes)"
