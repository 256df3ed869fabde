#!/usr/bin/env bash
# Runs one GoogleTest program as one CTest test and passes its output through.
# Exit status: the program's own when it fails; 77 (SKIP_RETURN_CODE: CTest reports "skipped")
# when no case failed but at least one was skipped, so a skipped case is never counted as a
# pass; 0 when every case ran and passed.
set -uo pipefail
log=$(mktemp)
trap 'rm -f "$log"' EXIT
"$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
if ((status == 0)) && grep -q '^\[  SKIPPED \]' "$log"; then
  echo "run_gtest: the cases listed as SKIPPED above did not run; reported as skipped, not passed"
  exit 77
fi
exit "$status"
