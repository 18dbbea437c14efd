#!/usr/bin/env bash
# The main job: set up, then run the headless batch command on the bundled sample models
# (samples/) and write everything into out/ (override with SKELFORM_OUT). Extra arguments are
# passed on to scripts/batch_thumbnails.py (e.g. --resolution 128 --formats seg,json).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${SKELFORM_OUT:-$ROOT/out}"
cd "$ROOT"

bash "$ROOT/scripts/setup.sh"

# Blender 3.4 from Debian runs the batch script on the system /usr/bin/python3 (3.11), the same
# interpreter setup.sh built the module for. --python-exit-code 1 makes a failing script fail the
# process (Blender would exit 0 otherwise).
status=0
blender --background --factory-startup --python-exit-code 1 \
  --python "$ROOT/scripts/batch_thumbnails.py" -- --input "$ROOT/samples" --output "$OUT" "$@" || status=$?

echo
if [[ -f "$OUT/report.json" ]]; then
  /usr/bin/python3 - "$OUT" <<'PY'
import json, os, sys
out = sys.argv[1]
with open(os.path.join(out, "report.json")) as f:
    models = json.load(f).get("models", [])
for m in models:
    state = "ok" if not m.get("error") else "FAILED: " + str(m["error"])
    ms = m.get("pipeline_ms")
    print("  %-12s faces=%-7s parts=%-4s pipeline_ms=%-9s %s" % (
        m.get("name"), m.get("faces"), m.get("parts"), "%.1f" % ms if isinstance(ms, (int, float)) else "-", state))
PY
fi
echo "results: $OUT  (report: $OUT/report.json; per model: $OUT/<name>/parts.seg, skeleton.json, ...)"
[[ -f "$OUT/index.html" ]] && echo "gallery: $OUT/index.html"
if [[ $status -ne 0 ]]; then echo "run: the batch command reported failures (exit $status)" >&2; fi
exit $status
