#!/usr/bin/env bash
# A one-node Slurm on this machine, then the ignored test that submits a sweep as an array job:
#   bash scripts/slurm-local.sh            # installs slurm-wlm + munge (apt-get, as root), runs the test
#   bash scripts/slurm-local.sh --shell    # the same Slurm, then a shell to try sbatch/squeue by hand
# The daemons run from a private folder (STATE, default /tmp/riedel-slurm) and are stopped by their
# pid files when this script exits. Needs root (SlurmUser=root) and Debian's packages.
set -euo pipefail
cd "$(dirname "$0")/.."
STATE=${STATE:-/tmp/riedel-slurm}
CPUS=${CPUS:-2}

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge
fi

HOST=$(hostname -s)
MEM_MB=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
mkdir -p "$STATE"/{spool,state,log,munge,run}
chmod 711 "$STATE/munge"
cat >"$STATE/slurm.conf" <<EOF
ClusterName=riedel-local
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=$STATE/run/slurmctld.pid
SlurmdPidFile=$STATE/run/slurmd.pid
SlurmdSpoolDir=$STATE/spool
StateSaveLocation=$STATE/state
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
KillWait=30
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$STATE/slurm.conf"

stop() {
    for p in slurmd slurmctld; do
        if [ -s "$STATE/run/$p.pid" ]; then kill "$(cat "$STATE/run/$p.pid")" 2>/dev/null || true; fi
    done
    if [ -s "$STATE/munge/munged.pid" ]; then kill "$(cat "$STATE/munge/munged.pid")" 2>/dev/null || true; fi
}
trap stop EXIT

if [ ! -s "$STATE/munge/munge.key" ]; then
    dd if=/dev/urandom of="$STATE/munge/munge.key" bs=1 count=1024 status=none
    chmod 400 "$STATE/munge/munge.key"
fi
munged --force --key-file="$STATE/munge/munge.key" --socket="$STATE/munge/munge.socket" \
    --pid-file="$STATE/munge/munged.pid" --log-file="$STATE/munge/munged.log" \
    --seed-file="$STATE/munge/munged.seed"
# slurm finds munge through its default socket path; point it at ours
mkdir -p /run/munge
ln -sf "$STATE/munge/munge.socket" /run/munge/munge.socket.2
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do
    if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then break; fi
    sleep 1
done
sinfo
if [ "${1:-}" = "--shell" ]; then
    echo "Slurm is up (SLURM_CONF=$SLURM_CONF); exit the shell to stop it"
    bash -i
    exit
fi
start=$(date +%s)
cargo test --test sweep_cluster slurm_array_job_matches_local_sweep -- --ignored --nocapture
echo "slurm test: $(( $(date +%s) - start )) s"
