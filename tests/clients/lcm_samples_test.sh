#!/usr/bin/env bash
# lcm_samples_test.sh SGAD_BENCH LCM_TAIL_PY OUT: `sgad-bench lcm --samples OUT` with 1 client
# and 3 rounds writes 12 lines (both receive modes, each with both send modes), and
# lcm_tail.py reads them as 3 rounds per pair of modes.
set -euo pipefail
bench=$1 tail_py=$2 out=$3
echo stale > "$out"  # emptied by the command
"$bench" lcm --clients 1 --decisions 3 --samples "$out"
lines=$(wc -l < "$out")
[ "$lines" -eq 12 ] || { echo "expected 12 sample lines, got $lines"; exit 1; }
summary=$(python3 "$tail_py" "$out")
echo "$summary"
[ "$(grep -c '"rounds": 3' <<<"$summary")" -eq 4 ] || { echo "expected four pairs of modes of 3 rounds"; exit 1; }
