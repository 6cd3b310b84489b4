#!/usr/bin/env bash
# The paper's experiments, one command per figure: generates the rollout configs of each
# figure from its spec (scripts/paper/<fig>.json) into results/paper/<fig>/configs/, runs
# them resumably with sgad-rollout inside a private network namespace into
# results/paper/<fig>/runs/<config>/, merges them into results/paper/<fig>/results.jsonl
# and episodes.jsonl, plots results/paper/<fig>/<fig>.png and rewrites
# results/paper/REPORT.md. Configurations whose models do not exist yet are skipped with
# a message; the others run.
#
# Usage: sudo scripts/paper.sh fig2|fig3|fig4|fig5|fig6|fig7|fig8|realtime|all|report
#                              [--episodes N] [--build DIR] [--into-results]
#                              [--slurm [--dry-run] [--set slurm.KEY=VALUE ...]]
#   --episodes N    episodes per configuration (default: the spec's, 100 or 50). When the
#                   figure has committed results, the N-episode run goes into
#                   DIR/paper_check/ and its episodes are compared bit for bit with the
#                   committed ones (exit status 1 if any differ); --into-results runs into
#                   results/paper/ instead (resuming it).
#   --build DIR     the build directory (default: build)
#   --slurm         submit each of the figure's sweeps to Slurm instead of running them
#                   (sgad-rollout --slurm: one array task per shard, a merge job each);
#                   the last merge job also waits for the other sweeps' merges and then
#                   collects, plots and rewrites the report. Needs no root here.
#   --dry-run       with --slurm: print the batch scripts, submit nothing
#   --set K=V       with --slurm: a setting of every sweep, e.g. slurm.partition=short
# A killed run continues where it stopped: re-run the same command (with --slurm:
# resubmit; shards already complete are skipped).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build="$root/build"
episodes=0
into=0
slurm=0
dry_run=0
sets=()
figs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --episodes) episodes="$2"; shift 2 ;;
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --into-results) into=1; shift ;;
    --slurm) slurm=1; shift ;;
    --dry-run) dry_run=1; shift ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    all) figs=(fig8 fig2 fig3 fig4 fig5 fig6 fig7 realtime); shift ;;
    fig[2-8]|realtime) figs+=("$1"); shift ;;
    report) shift ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    *) echo "paper.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
done
py() { python3 "$root/scripts/paper/paper.py" "$@"; }
if [ ${#figs[@]} -eq 0 ]; then py report; echo "wrote results/paper/REPORT.md"; exit 0; fi
[ -x "$build/bin/sgad-rollout" ] || { echo "paper.sh: no $build/bin/sgad-rollout: build first" >&2; exit 2; }
if [ "$dry_run" -eq 1 ] && [ "$slurm" -eq 0 ]; then echo "paper.sh: --dry-run goes with --slurm" >&2; exit 2; fi
if [ ${#sets[@]} -gt 0 ] && [ "$slurm" -eq 0 ]; then echo "paper.sh: --set goes with --slurm" >&2; exit 2; fi
[ "$dry_run" -eq 1 ] || command -v gnuplot >/dev/null ||
  echo "paper.sh: gnuplot is missing (scripts/install_deps.sh); no plots" >&2

if [ "$slurm" -eq 0 ]; then
  # shellcheck source=lib/netns.sh
  source "$root/scripts/lib/netns.sh"
  netns_require_root
  netns_host paper
fi

# Submits the figure's sweeps (the RUN configs of $plan_out) to Slurm; the last sweep's
# merge job waits for the others' merges, then collects, plots and writes the report.
submit_fig() {
  local fig=$1 out=$2 check=$3 configs=() line i merges=() then json id
  while IFS= read -r line; do
    case "$line" in
      RUN\ *) configs+=("${line#RUN }") ;;
      SKIP\ *) echo "skipped ${line#SKIP }" ;;
      WARN\ *) echo "warning: ${line#WARN }" >&2 ;;
      *) echo "$line" ;;
    esac
  done <<<"$plan_out"
  then="\"python3 '$root/scripts/paper/paper.py' collect $fig --root '$out'\""
  [ "$check" -eq 1 ] && then+=", \"python3 '$root/scripts/paper/paper.py' compare $fig --check '$out'\""
  then+=", \"python3 '$root/scripts/paper/paper.py' report\""
  for i in "${!configs[@]}"; do
    local config=${configs[$i]} name extra=()
    name=$(basename "$config" .yaml)
    echo "-- $name"
    extra=(--set "slurm.job_name=sgad-$fig-$name")
    if [ "$i" -eq $((${#configs[@]} - 1)) ]; then
      extra+=(--set "slurm.then=[$then]")
      [ ${#merges[@]} -gt 0 ] && extra+=(--set "slurm.merge_after=[$(IFS=,; echo "${merges[*]}")]")
    fi
    if [ "$dry_run" -eq 1 ]; then
      if [ "$i" -gt 0 ] && [ "$i" -eq $((${#configs[@]} - 1)) ]; then
        echo "# (when submitted, this sweep's merge job also waits for the merge jobs of the $i sweeps above)"
      fi
      "$build/bin/sgad-rollout" --config "$config" --set bin_dir="$build/bin" "${extra[@]}" "${sets[@]}" \
        --slurm --dry-run || status=1
      continue
    fi
    if ! json=$("$build/bin/sgad-rollout" --config "$config" --set bin_dir="$build/bin" "${extra[@]}" \
        "${sets[@]}" --slurm); then
      echo "paper.sh: $fig: submitting $name failed" >&2
      status=1
      return
    fi
    id=$(sed -n 's/.*"merge_job":"\([0-9]*\)".*/\1/p' <<<"$json")
    merges+=("$id")
  done
  [ "$dry_run" -eq 1 ] || echo "$fig: submitted; the report is rewritten when merge job ${merges[-1]:-?} ends"
}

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
  if [ "$slurm" -eq 1 ]; then
    if [ "$dry_run" -eq 1 ]; then
      # The configs of a dry run go to a scratch folder; nothing under results/ changes.
      scratch=$(mktemp -d)
      plan_out=$(py "${plan_args[@]}" --config-dir "$scratch")
    else
      plan_out=$(py "${plan_args[@]}")
    fi
    submit_fig "$fig" "$out" "$check"
    [ "$dry_run" -eq 1 ] && rm -rf "$scratch"
    continue
  fi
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
if [ "$slurm" -eq 0 ]; then
  py report
  echo "wrote results/paper/REPORT.md"
fi
exit $status
