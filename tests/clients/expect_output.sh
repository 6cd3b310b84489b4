#!/usr/bin/env bash
# expect_output.sh REGEX CMD...: passes when CMD exits 0 and its output (stdout and
# stderr together) contains a match of REGEX (Python's re syntax, searched over the whole
# output, so a newline in REGEX spans lines).
set -u
regex="$1"
shift
output=$("$@" 2>&1)
rc=$?
printf '%s\n' "$output"
if [ "$rc" -ne 0 ]; then echo "expected exit code 0, got $rc"; exit 1; fi
if ! python3 -c 'import re, sys; sys.exit(0 if re.search(sys.argv[1], sys.stdin.read()) else 1)' "$regex" <<<"$output"; then
  echo "output does not match: $regex"
  exit 1
fi
exit 0
