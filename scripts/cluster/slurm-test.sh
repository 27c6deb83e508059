#!/usr/bin/env bash
# Prove the Slurm job script on a real scheduler: start a one-node Slurm cluster from Debian's
# packages on this machine (as root, no systemd), submit the tiny experiment as a two-task job
# array, merge the shards, compare with the unsharded run, stop the daemons.
# Needs root and apt (installs slurm-wlm and munge if missing). About a minute.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1 ||
    { apt-get update -qq && apt-get install -y -qq slurm-wlm munge >/dev/null; }
fi
# The test profile's binary (the test command has built it, and says where in $COSMO_BIN): the
# tiny experiment needs no more, and a release build alone would take longer than the whole check.
[ -n "${COSMO_BIN:-}" ] || cargo build --quiet --bin cosmo
cosmo=${COSMO_BIN:-$root/target/debug/cosmo}
work=$(mktemp -d /tmp/cosmo-slurm.XXXXXX)
chmod 755 "$work" # munged wants every folder above its socket executable by all
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT
host=$(hostname -s)
getent hosts "$host" >/dev/null || { echo "the short hostname $host does not resolve" >&2; exit 1; }

# munge: a key in a 700 folder, the socket in a 755 folder.
mkdir -p "$work/munge/key" "$work/munge/run" "$work/munge/lib"
chmod 755 "$work/munge"
chmod 700 "$work/munge/key"; chmod 755 "$work/munge/run"
mungekey -c -k "$work/munge/key/munge.key"
munged -F --key-file="$work/munge/key/munge.key" --socket="$work/munge/run/munge.socket.2" \
  --pid-file="$work/munge/run/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/lib/munged.seed" > "$work/munge/out" 2>&1 &
pids+=($!)

mkdir -p "$work/slurm/state" "$work/slurm/spool" "$work/out"
export SLURM_CONF=$work/slurm/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=cosmo
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/run/munge.socket.2
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/slurmctld.log
SlurmdLogFile=$work/slurm/slurmd.log
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
# Slurm authenticates through munged's socket: wait until munged answers on it.
for _ in $(seq 100); do
  munge -n -S "$work/munge/run/munge.socket.2" 2>/dev/null | unmunge -S "$work/munge/run/munge.socket.2" >/dev/null 2>&1 && break
  sleep 0.1
done
munge -n -S "$work/munge/run/munge.socket.2" >/dev/null 2>&1 ||
  { echo "munged never answered on its socket"; cat "$work/munge/munged.log" "$work/munge/out"; exit 1; }
slurmctld -D -f "$SLURM_CONF" > "$work/slurm/ctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/slurm/d.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %T | grep -q idle || { echo "the node never came up"; tail -5 "$work/slurm/slurmctld.log" "$work/slurm/slurmd.log" "$work/slurm/d.out" "$work/munge/munged.log"; exit 1; }

exp=$root/robots/experiments/tiny.experiment
job=$(cd "$work/out" && COSMO=$cosmo sbatch --parsable --array=0-1 --cpus-per-task=1 \
  "$root/scripts/cluster/experiment.sbatch" "$exp" "$work/out/shards")
echo "submitted job array $job"
for _ in $(seq 300); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$job")" ] || { echo "the job array did not finish in 5 minutes"; exit 1; }
ls "$work/out/shards"
"$cosmo" merge "$work/out/shards"/shard-*.json --out "$work/merged.json"
"$cosmo" experiment "$exp" --out "$work/whole.json" 2>/dev/null
if cmp -s "$work/merged.json" "$work/whole.json"; then
  echo "slurm: 2-task job array merged = unsharded run, bit for bit"
else
  echo "slurm: the merged shards differ from the unsharded run"; diff "$work/merged.json" "$work/whole.json" | head; exit 1
fi

# The healthy runs planned once, in a job of their own, and handed to the array through HEALTHY
# (docs/cluster.md): the array waits for that job, plans none of them, and merges to the same file.
# Handed the first array's checkpoints through MEMO as well, it reuses their plans and re-learnings.
healthy=$(cd "$work/out" && sbatch --parsable --cpus-per-task=1 \
  --wrap "$cosmo experiment $exp --healthy-only --out $work/out/healthy.json")
job=$(cd "$work/out" && COSMO=$cosmo HEALTHY=$work/out/healthy.json \
  MEMO="$work/out/shards/checkpoint-0.json $work/out/shards/checkpoint-1.json" sbatch --parsable \
  --dependency=afterok:"$healthy" --export=ALL --array=0-1 --cpus-per-task=1 \
  "$root/scripts/cluster/experiment.sbatch" "$exp" "$work/out/shards-healthy")
echo "submitted healthy job $healthy and job array $job after it"
for _ in $(seq 300); do
  [ -z "$(squeue -h -j "$healthy,$job" 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$healthy,$job")" ] || { echo "the healthy job and its array did not finish in 5 minutes"; exit 1; }
grep -q "2 healthy runs taken from" "$work/out"/cosmo-experiment-"$job"_0.log ||
  { echo "the array's task 0 did not take the healthy runs"; cat "$work/out"/cosmo-experiment-"$job"_0.log; exit 1; }
grep -q "remembered from $work/out/shards/checkpoint-1.json" "$work/out"/cosmo-experiment-"$job"_0.log &&
  ! grep -q " 0 reused" "$work/out"/cosmo-experiment-"$job"_0.log ||
  { echo "the array's task 0 did not reuse the first array's work"; cat "$work/out"/cosmo-experiment-"$job"_0.log; exit 1; }
"$cosmo" merge "$work/out/shards-healthy"/shard-*.json --out "$work/merged-healthy.json"
if cmp -s "$work/merged-healthy.json" "$work/whole.json"; then
  echo "slurm: healthy job, then a 2-task array taking its runs: merged = unsharded run, bit for bit"
else
  echo "slurm: the array that took the healthy runs differs from the unsharded run"; diff "$work/merged-healthy.json" "$work/whole.json" | head; exit 1
fi
