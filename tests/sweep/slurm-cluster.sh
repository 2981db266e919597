#!/usr/bin/env bash
# A one-node Slurm cluster in a folder, for the sweep tests (root, no systemd; docs/studies.md).
#   tests/sweep/slurm-cluster.sh start DIR [GPUS]   write DIR/etc/slurm.conf, start munged, slurmctld, slurmd
#   tests/sweep/slurm-cluster.sh stop DIR           stop them by their pid files
#   tests/sweep/slurm-cluster.sh env DIR            print the export line for SLURM_CONF
# GPUS (default 1) fake GPUs: character devices DIR/dev/nvidiaN for GRES, with AutoDetect=off.
# Exit 77 when not root or a binary is missing (CTest SKIP_RETURN_CODE).
set -euo pipefail
cmd=${1:?usage: slurm-cluster.sh start|stop|env DIR [GPUS]}
dir=${2:?usage: slurm-cluster.sh start|stop|env DIR [GPUS]}
gpus=${3:-1}

stop_pid() {  # stop the daemon whose pid file is $1, wait up to 10 s
  local f=$1 pid
  [[ -s $f ]] || return 0
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

case $cmd in
  env)
    echo "export SLURM_CONF=$dir/etc/slurm.conf"
    exit 0 ;;
  stop)
    stop_pid "$dir/run/slurmd.pid"
    stop_pid "$dir/run/slurmctld.pid"
    stop_pid "$dir/run/munged.pid"
    exit 0 ;;
  start) ;;
  *) echo "slurm-cluster.sh: unknown command '$cmd' (start, stop, env)" >&2; exit 2 ;;
esac

if [[ $(id -u) -ne 0 ]]; then echo "slurm-cluster.sh: SKIP: needs root (daemons, GRES device nodes)"; exit 77; fi
for b in munged munge unmunge slurmctld slurmd sbatch srun sinfo scontrol; do
  command -v "$b" >/dev/null || { echo "slurm-cluster.sh: SKIP: $b not installed (scripts/install-deps.sh installs munge and slurm-wlm)"; exit 77; }
done
[[ -r /etc/munge/munge.key ]] || { echo "slurm-cluster.sh: /etc/munge/munge.key missing (the munge package writes it)" >&2; exit 1; }

mkdir -p "$dir"/{etc,run,log,state,spool,dev,munge}
dir=$(cd "$dir" && pwd)
chmod 755 "$dir"
host=$(hostname -s)
getent hosts "$host" >/dev/null || { echo "slurm-cluster.sh: host name '$host' does not resolve" >&2; exit 1; }
cpus=$(nproc)
# free ports, so that another Slurm on this machine (or a test's leftover) is left alone
read -r ctld_port slurmd_port < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("", 0))
print(*[x.getsockname()[1] for x in s])')
mem=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
mem=$((mem * 9 / 10))

# munged with its own socket, so that a munged already running elsewhere is left alone.
chown munge:munge "$dir/munge"
chmod 755 "$dir/munge"
runuser -u munge -- /usr/sbin/munged --socket="$dir/munge/munge.socket" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" --force
for _ in $(seq 50); do [[ -s $dir/munge/munged.pid ]] && break; sleep 0.1; done
cp "$dir/munge/munged.pid" "$dir/run/munged.pid"
munge -S "$dir/munge/munge.socket" -n | unmunge -S "$dir/munge/munge.socket" >/dev/null \
  || { echo "slurm-cluster.sh: munge does not round-trip (see $dir/munge/munged.log)" >&2; exit 1; }

gres_node=""
: > "$dir/etc/gres.conf"
echo "AutoDetect=off" >> "$dir/etc/gres.conf"
if ((gpus > 0)); then
  for ((i = 0; i < gpus; i++)); do
    [[ -e $dir/dev/nvidia$i ]] || mknod "$dir/dev/nvidia$i" c 195 "$i"
    echo "NodeName=$host Name=gpu File=$dir/dev/nvidia$i" >> "$dir/etc/gres.conf"
  done
  gres_node=" Gres=gpu:$gpus"
fi

cat > "$dir/etc/slurm.conf" <<CONF
ClusterName=hfdemtest
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
MailProg=/bin/true
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
MinJobAge=300
KillWait=5
GresTypes=gpu
NodeName=$host CPUs=$cpus RealMemory=$mem$gres_node State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

export SLURM_CONF=$dir/etc/slurm.conf
slurmctld -i
slurmd
for _ in $(seq 100); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [[ $state == idle ]] && break
  sleep 0.2
done
if [[ $state != idle ]]; then
  echo "slurm-cluster.sh: node $host is '${state:-unreachable}' after 20 s (see $dir/log/)" >&2
  tail -5 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
  exit 1
fi
echo "slurm-cluster.sh: node $host idle ($cpus CPUs, $gpus GPUs), SLURM_CONF=$SLURM_CONF"
