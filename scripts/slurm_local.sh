#!/usr/bin/env bash
# A real single-node SLURM on this machine, for tests/workflow/test_slurm.py (or to try the slurm profile):
#   bash scripts/slurm_local.sh install      Debian's slurm-wlm and munge (root; no-op when installed)
#   bash scripts/slurm_local.sh start DIR    munged + slurmctld + slurmd, configuration, state and logs in
#                                            DIR, linked as /etc/slurm/slurm.conf (the place every SLURM
#                                            command looks; the Snakemake plugin drops SLURM_* variables,
#                                            SLURM_CONF included, inside its jobs); waits until the node is
#                                            idle.  Refuses where /etc/slurm/slurm.conf already exists.
#   bash scripts/slurm_local.sh stop DIR     stops the three daemons started in DIR (by their pid files)
#                                            and removes the link
# Configuration: one node (this host, all its CPUs, 90 % of its memory) in partition `local`,
# ProctrackType=proctrack/linuxproc and TaskPlugin=task/none (no cgroups needed), no accounting (so
# sacct cannot report job states: use `--slurm-status-command squeue`), MinJobAge 600 s so squeue keeps
# finished jobs long enough for the Snakemake plugin to see them.  Ports: SLURM_LOCAL_PORT (default
# 6817) for slurmctld, +1 for slurmd.
set -euo pipefail

cmd=${1:-}
dir=${2:-}

install() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null \
      && command -v sbatch >/dev/null; then
    return 0
  fi
  if [[ $(id -u) != 0 ]]; then
    echo "slurm_local: slurm-wlm and munge are not installed and installing them needs root" >&2
    return 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends slurm-wlm munge
}

start() {
  [[ -n $dir ]] || { echo "usage: $0 start DIR" >&2; exit 2; }
  if [[ -e /etc/slurm/slurm.conf || -L /etc/slurm/slurm.conf ]]; then
    echo "slurm_local: /etc/slurm/slurm.conf exists (a SLURM configured here already): not starting" >&2
    return 1
  fi
  mkdir -p "$dir"/{state,spool}
  dir=$(cd "$dir" && pwd)
  # munged runs as user munge: its socket and files in a folder that user can reach (DIR may sit in a
  # private temporary folder); its path is kept in DIR/munge_dir for stop
  local mdir
  mdir=$(mktemp -d /tmp/slurm_local_munge.XXXXXX)
  chmod 755 "$mdir"
  echo "$mdir" > "$dir/munge_dir"
  local host cpus mem port
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) * 9 / 10 / 1024 ))
  port=${SLURM_LOCAL_PORT:-6817}
  # munge: the package's key, or a fresh one
  if [[ ! -s /etc/munge/munge.key ]]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    chown munge:munge /etc/munge/munge.key 2>/dev/null || true
    chmod 400 /etc/munge/munge.key
  fi
  chown munge:munge "$mdir" 2>/dev/null || true
  mkdir -p /var/log/munge /var/lib/munge
  chown munge:munge /var/log/munge /var/lib/munge 2>/dev/null || true
  local muser=()
  id munge >/dev/null 2>&1 && muser=(runuser -u munge --)
  "${muser[@]}" /usr/sbin/munged --socket="$mdir/munge.socket" --pid-file="$mdir/munged.pid" \
    --log-file="$mdir/munged.log" --seed-file="$mdir/munged.seed"
  cat > "$dir/slurm.conf" <<EOF
ClusterName=slugflow
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$mdir/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  mkdir -p /etc/slurm
  ln -s "$SLURM_CONF" /etc/slurm/slurm.conf
  /usr/sbin/slurmctld -f "$SLURM_CONF"
  /usr/sbin/slurmd -f "$SLURM_CONF" -N "$host"
  for _ in $(seq 60); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qx idle; then
      echo "export SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    sleep 1
  done
  echo "slurm_local: node $host not idle after 60 s; logs in $dir" >&2
  sinfo -N >&2 || true
  return 1
}

stop() {
  [[ -n $dir ]] || { echo "usage: $0 stop DIR" >&2; exit 2; }
  local f pid mdir=""
  [[ -s $dir/munge_dir ]] && mdir=$(cat "$dir/munge_dir")
  for f in "$dir/slurmd.pid" "$dir/slurmctld.pid" ${mdir:+"$mdir/munged.pid"}; do
    [[ -s $f ]] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  [[ -n $mdir && -d $mdir && $mdir == /tmp/slurm_local_munge.* ]] && rm -rf "$mdir"
  if [[ -L /etc/slurm/slurm.conf && $(readlink /etc/slurm/slurm.conf) == "$(cd "$dir" && pwd)/slurm.conf" ]]; then
    rm -f /etc/slurm/slurm.conf
  fi
}

case $cmd in
  install) install ;;
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 install | start DIR | stop DIR" >&2; exit 2 ;;
esac
