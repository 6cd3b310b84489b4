#!/usr/bin/env bash
# The paper's experiments, one command per figure: generates the rollout configs of each
# figure from its spec (scripts/paper/<fig>.json) into results/paper/<fig>/configs/, runs
# them resumably with sgad-rollout inside a private network namespace into
# results/paper/<fig>/runs/<config>/, merges them into results/paper/<fig>/results.jsonl
# and episodes.jsonl, plots results/paper/<fig>/<fig>.png and rewrites
# results/paper/REPORT.md. Configurations whose models do not exist yet are skipped with
# a message; the others run.
#
# Usage: sudo scripts/paper.sh fig2|fig3|fig4|fig5|fig6|fig7|fig8|all|report
#                              [--episodes N] [--build DIR] [--into-results]
#   --episodes N    episodes per configuration (default: the spec's, 100 or 50). When the
#                   figure has committed results, the N-episode run goes into
#                   DIR/paper_check/ and its episodes are compared bit for bit with the
#                   committed ones (exit status 1 if any differ); --into-results runs into
#                   results/paper/ instead (resuming it).
#   --build DIR     the build directory (default: build)
# A killed run continues where it stopped: re-run the same command.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build="$root/build"
episodes=0
into=0
figs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --episodes) episodes="$2"; shift 2 ;;
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --into-results) into=1; shift ;;
    all) figs=(fig8 fig2 fig3 fig4 fig5 fig6 fig7); shift ;;
    fig[2-8]) figs+=("$1"); shift ;;
    report) shift ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "paper.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
done
py() { python3 "$root/scripts/paper/paper.py" "$@"; }
if [ ${#figs[@]} -eq 0 ]; then py report; echo "wrote results/paper/REPORT.md"; exit 0; fi
[ -x "$build/bin/sgad-rollout" ] || { echo "paper.sh: no $build/bin/sgad-rollout: build first" >&2; exit 2; }
command -v gnuplot >/dev/null || echo "paper.sh: gnuplot is missing (scripts/install_deps.sh); no plots" >&2

# shellcheck source=lib/netns.sh
source "$root/scripts/lib/netns.sh"
netns_require_root
netns_host paper

status=0
for fig in "${figs[@]}"; do
  out="$root/results/paper"
  check=0
  if [ "$episodes" -gt 0 ] && [ "$into" -eq 0 ] && [ -s "$out/$fig/episodes.jsonl" ]; then
    out="$build/paper_check"
    check=1
    rm -rf "${out:?}/$fig"
  fi
  echo "== $fig ($(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["title"])' "scripts/paper/$fig.json")) =="
  plan_args=(plan "$fig" --root "$out")
  [ "$episodes" -gt 0 ] && plan_args+=(--episodes "$episodes")
  while IFS= read -r line; do
    case "$line" in
      RUN\ *)
        config=${line#RUN }
        echo "-- $(basename "$config" .yaml)"
        if ! netns_exec paper env LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0" \
            "$build/bin/sgad-rollout" --config "$config" --set bin_dir="$build/bin"; then
          echo "paper.sh: $fig: $(basename "$config" .yaml) failed; re-run to resume" >&2
          status=1
        fi ;;
      SKIP\ *) echo "skipped ${line#SKIP }" ;;
      WARN\ *) echo "warning: ${line#WARN }" >&2 ;;
      *) echo "$line" ;;
    esac
  done < <(py "${plan_args[@]}")
  py collect "$fig" --root "$out"
  if [ "$check" -eq 1 ]; then
    py compare "$fig" --check "$out" || status=1
  fi
done
py report
echo "wrote results/paper/REPORT.md"
exit $status
