#!/usr/bin/env bash
# expect_failure.sh PATTERN CMD...: passes when CMD exits non-zero and its output
# contains PATTERN (a fixed string).
set -u
pattern="$1"
shift
output=$("$@" 2>&1)
rc=$?
printf '%s\n' "$output"
if [ "$rc" -eq 0 ]; then echo "expected a failure, got exit code 0"; exit 1; fi
if ! grep -qF -- "$pattern" <<<"$output"; then echo "output lacks: $pattern"; exit 1; fi
exit 0
