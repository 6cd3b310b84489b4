#!/usr/bin/env bash
# sgad-rollout --slurm on a real single-node Slurm cluster: starts munged, slurmctld and
# slurmd (Debian's slurm-wlm) configured in a temporary folder, all inside a private
# network namespace of this test, runs a small sweep (2 configurations x 6 episodes of
# short lockstep PushT) locally, submits the same sweep as an array job in shards of 2
# episodes, waits for it, and checks the merged episodes.jsonl and results.jsonl against
# the local run's bit for bit. Then: a resubmission with another shard size runs no shard
# and merges the same results; a sweep whose shard fails is named with its log. Every
# daemon is stopped at the end, also on failure. Exits 77 (skipped) where Slurm cannot
# start: not root, a binary missing, no network namespaces.
#
# Usage: slurm_cluster_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)

skip() { echo "SKIPPED: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (munged, slurmd as SlurmUser=root, network namespaces)"
for b in munged slurmctld slurmd sbatch squeue sinfo unshare ip python3; do
  command -v "$b" >/dev/null ||
    skip "$b is missing (scripts/install_deps.sh installs munge slurmctld slurmd slurm-client)"
done
if [ -z "${SGAD_SLURM_TEST_INSIDE:-}" ]; then
  unshare -n true 2>/dev/null || skip "no private network namespace allowed here (unshare -n)"
  # The whole cluster lives in a namespace of its own: its ports and traffic never
  # reach the machine's network, and concurrent tests cannot collide.
  exec unshare -n env SGAD_SLURM_TEST_INSIDE=1 "$0" "$@"
fi
ip link set lo up
# Slurm resolves addresses with AI_ADDRCONFIG, which needs an IPv4 address besides
# 127.0.0.1 to exist; a second loopback address is enough.
ip addr add 127.0.0.2/8 dev lo
ip route add 224.0.0.0/4 dev lo

tmp=$(mktemp -d /tmp/sgad_slurm_test.XXXXXX)
pids=()
cleanup() {
  local rc=$? p
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    echo "---- daemon logs (failure)"
    tail -n 30 "$tmp"/log/*.log 2>/dev/null || true
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() { echo "FAILED: $*" >&2; exit 1; }

mkdir -p "$tmp"/{munge,state,spool,log}
chmod 700 "$tmp/munge"
head -c 1024 /dev/urandom >"$tmp/munge/munge.key"
chmod 400 "$tmp/munge/munge.key"
cat >"$tmp/slurm.conf" <<EOF
ClusterName=sgadtest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=sgad Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$tmp/slurm.conf

munged -F -f --socket="$tmp/munge/munge.socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/seed" \
  >"$tmp/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$tmp/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$tmp/munge/munge.socket" ] || skip "munged did not start: $(cat "$tmp/log/munged.out")"
slurmctld -D -f "$SLURM_CONF" >"$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$tmp/log/slurmd.out" 2>&1 &
pids+=($!)
state=
for _ in $(seq 60); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || skip "the single-node Slurm did not come up (node state '$state'); see $tmp/log"
echo "slurm: one node, 2 CPUs, up"

rollout=$build/bin/sgad-rollout
sweep=(--checkpoint "$src/models/pusht_strong.h5" --sampler random --sampler selfgad:beta=1000
       --horizon 4 --episodes 6 --sims 2 --set "sim_overrides=[task_config.horizon=20]" --json --quiet)
slurm=(--slurm --set slurm.shard_episodes=2 --set slurm.cpus_per_task=1 --set slurm.time=10
       --set slurm.merge_time=5 --set slurm.partition=sgad)

echo "-- the local run"
"$rollout" "${sweep[@]}" --out-dir "$tmp/local" --set "lcm.url=udpm://239.255.76.67:7667?ttl=0" \
  >"$tmp/local.out" 2>"$tmp/local.err" || { cat "$tmp/local.err"; fail "the local run failed"; }

echo "-- the same sweep as a Slurm array job in shards of 2"
"$rollout" "${sweep[@]}" --out-dir "$tmp/slurm" "${slurm[@]}" --slurm-wait 150 \
  >"$tmp/submit.out" 2>&1 || { cat "$tmp/submit.out"; tail -n 20 "$tmp"/slurm/shards/*/*/slurm.log; fail "the Slurm sweep failed"; }
cat "$tmp/submit.out"
grep -q '"to_run":6' "$tmp/submit.out" || fail "expected 6 shards to run"
for log in "$tmp"/slurm/shards/*/*/slurm.log; do
  grep -q "^== exit 0" "$log" || fail "$log: the shard did not end with exit 0"
  if grep -q "no private network namespace" "$log"; then fail "$log: the shard ran outside a namespace"; fi
done

# Bit for bit: results.jsonl without the wall time; episodes.jsonl without the client
# (which simulator ran a seed depends on how seeds were split). The merged file lists
# each configuration's episodes in seed order.
compare() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
local, merged = sys.argv[1], sys.argv[2]
def lines(path, drop):
    out = []
    for line in open(path):
        j = json.loads(line)
        for k in drop:
            j.pop(k, None)
        out.append(json.dumps(j, sort_keys=True))
    return out
rl, rm = lines(local + "/results.jsonl", ["wall_s"]), lines(merged + "/results.jsonl", ["wall_s"])
assert len(rl) == 2, rl
assert rl == rm, "results differ:\n%s\n%s" % ("\n".join(rl), "\n".join(rm))
el, em = lines(local + "/episodes.jsonl", ["client"]), lines(merged + "/episodes.jsonl", ["client"])
assert len(el) == 12, el
assert sorted(el) == sorted(em), "episodes differ:\n%s\n%s" % ("\n".join(sorted(el)), "\n".join(sorted(em)))
order = [(json.loads(l)["run"], json.loads(l)["seed"]) for l in em]
runs = [json.loads(l)["run"] for l in rl]
assert order == [(r, 100000 + j) for r in runs for j in range(6)], order
print("%s: %d results and %d episodes bit-identical to the local run" % (merged, len(rm), len(em)))
EOF
}
compare "$tmp/local" "$tmp/slurm"

echo "-- resubmitted in shards of 3: every seed is logged, so no shard runs; the merge alone"
slurm3=("${slurm[@]}" --set slurm.shard_episodes=3)
"$rollout" "${sweep[@]}" --out-dir "$tmp/slurm" "${slurm3[@]}" --slurm-wait 120 >"$tmp/resubmit.out" 2>&1 ||
  { cat "$tmp/resubmit.out"; fail "the resubmission failed"; }
cat "$tmp/resubmit.out"
grep -q '"array_job":"","merge_job":"[0-9]*","shards":4,"to_run":0' "$tmp/resubmit.out" ||
  fail "the resubmission should run no shard"
compare "$tmp/local" "$tmp/slurm"

echo "-- a shard that fails is named with its log"
rc=0
"$rollout" --checkpoint "$src/README.md" --sampler random --horizon 4 --episodes 2 --sims 1 \
  --set "sim_overrides=[task_config.horizon=20]" --set ready_timeout_s=20 --out-dir "$tmp/broken" \
  "${slurm[@]}" --slurm-wait 120 >"$tmp/broken.out" 2>&1 || rc=$?
cat "$tmp/broken.out"
[ "$rc" -eq 1 ] || fail "a failed shard should fail --slurm-wait (exit $rc)"
log="$tmp/broken/shards/random_n1_h4_d0/seeds_100000-100001/slurm.log"
grep -qF "shard 0 (random_n1_h4_d0 seeds 100000-100001): 0 of 2 episodes logged, exit 1 job" "$tmp/broken.out" ||
  fail "the failed shard is not named"
grep -qF "its log: $log" "$tmp/broken.out" || fail "the failed shard's log is not named"
grep -q "sgad-policy exited early" "$log" || fail "the shard's log does not say what failed"
[ ! -e "$tmp/broken/results.jsonl" ] || fail "a failed sweep must not be merged"
echo "slurm_cluster_test: passed"
