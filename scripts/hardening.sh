#!/usr/bin/env bash
# Hardening checks for CI: the ASan+UBSan C++ test build, then a short libFuzzer run
# of every harness (FUZZ_SECONDS, default 60 each). Both always run; non-zero if either fails.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$(date +%s)
sanitize=0; fuzz=0
"$ROOT/scripts/sanitize.sh" || sanitize=$?
FUZZ_SECONDS="${FUZZ_SECONDS:-60}" "$ROOT/scripts/fuzz.sh" || fuzz=$?
echo "hardening.sh: sanitize $([ $sanitize -eq 0 ] && echo ok || echo FAILED), fuzz $([ $fuzz -eq 0 ] && echo ok || echo FAILED), $(( $(date +%s) - start )) s"
[ $sanitize -eq 0 ] && [ $fuzz -eq 0 ]
