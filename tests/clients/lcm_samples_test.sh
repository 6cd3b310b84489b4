#!/usr/bin/env bash
# lcm_samples_test.sh SGAD_BENCH LCM_TAIL_PY OUT: `sgad-bench lcm --samples OUT` with 1 client
# and 3 rounds writes 6 lines (both receive modes), and lcm_tail.py reads them as 3 rounds
# per mode.
set -euo pipefail
bench=$1 tail_py=$2 out=$3
echo stale > "$out"  # emptied by the command
"$bench" lcm --clients 1 --decisions 3 --samples "$out"
lines=$(wc -l < "$out")
[ "$lines" -eq 6 ] || { echo "expected 6 sample lines, got $lines"; exit 1; }
summary=$(python3 "$tail_py" "$out")
echo "$summary"
[ "$(grep -c '"rounds": 3' <<<"$summary")" -eq 2 ] || { echo "expected two modes of 3 rounds"; exit 1; }
