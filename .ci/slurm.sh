#!/usr/bin/env bash
# A one-node SLURM on this machine, for the tests of `shpb-study sweep --slurm`.
#
#   bash .ci/slurm.sh up     install Debian's slurmctld, slurmd, slurm-client and munge if
#                            missing, start munged, slurmctld and slurmd, wait until the node
#                            is idle; does nothing if they are already up
#   bash .ci/slurm.sh down   stop the daemons that `up` started (by their recorded PIDs) and
#                            nothing else
#
# State, spool, logs and PID records live in $SHPB_SLURM_DIR (default /tmp/shpb-slurm). The
# configuration goes to /etc/slurm/slurm.conf, where slurmctld, slurmd, sbatch and squeue all
# look; a slurm.conf this script did not write is never overwritten. Runs as root (as CI does).
set -euo pipefail

DIR="${SHPB_SLURM_DIR:-/tmp/shpb-slurm}"
CONF=/etc/slurm/slurm.conf
MARKER="# written by shpb-study .ci/slurm.sh"
PACKAGES=(slurmctld slurmd slurm-client munge)
IDLE_TIMEOUT_S=60

log() { echo "slurm.sh: $*" >&2; }
die() { log "error: $*"; exit 1; }

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ "${#missing[@]}" -eq 0 ] && return 0
  log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# The PID recorded for daemon $1, if that process is still alive and still that daemon (a PID
# can be reused after a restart of the machine).
live_pid() {
  local f="$DIR/started/$1.pid" pid
  [ -f "$f" ] || return 1
  pid=$(cat "$f")
  [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$1" ] && echo "$pid"
}

# Record that this script started daemon $1, whose own PID file is $2 (daemons fork).
record_started() {
  local name=$1 pidfile=$2 i
  for i in $(seq 1 100); do
    [ -s "$pidfile" ] && break
    sleep 0.1
  done
  [ -s "$pidfile" ] || die "$name wrote no PID file $pidfile (see $DIR/log)"
  cp "$pidfile" "$DIR/started/$name.pid"
}

munge_works() { munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munge() {
  if munge_works; then
    return 0 # a munged is running already (ours or the machine's): use it
  fi
  if [ ! -s /etc/munge/munge.key ]; then
    log "creating a munge key"
    if command -v mungekey >/dev/null; then
      mungekey --create --keyfile=/etc/munge/munge.key
    else
      dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
    fi
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  install -d -o munge -g munge -m 0755 /run/munge
  install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
  # munged refuses to run as root; its PID file goes where the munge user may write.
  install -d -o munge -g munge -m 0755 "$DIR/munge"
  rm -f "$DIR/munge/munged.pid"
  runuser -u munge -- /usr/sbin/munged --pid-file="$DIR/munge/munged.pid"
  record_started munged "$DIR/munge/munged.pid"
  munge_works || die "munged started but munge -n | unmunge fails"
}

write_conf() {
  if [ -f "$CONF" ] && ! grep -qF "$MARKER" "$CONF"; then
    die "$CONF exists and was not written by this script; not touching it"
  fi
  local host node
  host=$(hostname -s)
  # The node as slurmd sees it (CPUs, sockets, cores, memory): a mismatch would drain it.
  node=$(slurmd -C | head -n 1)
  case "$node" in NodeName=*) ;; *) die "slurmd -C printed no node line: $node" ;; esac
  mkdir -p /etc/slurm
  cat >"$CONF.tmp" <<EOF
$MARKER
ClusterName=shpb-ci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
$node State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$CONF.tmp" "$CONF"
}

start_daemon() {
  local name=$1
  if live_pid "$name" >/dev/null; then
    return 0
  fi
  rm -f "$DIR/$name.pid"
  "/usr/sbin/$name"
  record_started "$name" "$DIR/$name.pid"
}

wait_idle() {
  local i state
  for i in $(seq 1 $((IDLE_TIMEOUT_S * 2))); do
    state=$(sinfo -h -N -o %T 2>/dev/null | head -n 1 || true)
    case "$state" in
      idle | mixed | allocated) log "node is $state"; return 0 ;;
    esac
    sleep 0.5
  done
  log "the node did not become idle within ${IDLE_TIMEOUT_S} s (state '${state:-none}')"
  tail -n 20 "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" >&2 || true
  return 1
}

up() {
  [ "$(id -u)" -eq 0 ] || die "run as root"
  if live_pid slurmctld >/dev/null && live_pid slurmd >/dev/null && wait_idle; then
    log "already up"
    return 0
  fi
  install_packages
  mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log" "$DIR/started"
  start_munge
  write_conf
  start_daemon slurmctld
  start_daemon slurmd
  wait_idle
  # A node left down by an earlier run (e.g. after a reboot) is set back to service.
  if sinfo -h -N -o %T | grep -qE 'down|drain'; then
    scontrol update NodeName="$(hostname -s)" State=RESUME
    wait_idle
  fi
}

down() {
  local name pid i
  for name in slurmd slurmctld munged; do
    pid=$(live_pid "$name") || { rm -f "$DIR/started/$name.pid"; continue; }
    log "stopping $name (PID $pid)"
    kill "$pid"
    for i in $(seq 1 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
      log "$name (PID $pid) did not stop in 10 s; killing it"
      kill -9 "$pid" || true
    fi
    rm -f "$DIR/started/$name.pid"
  done
}

case "${1:-}" in
  up) up ;;
  down) down ;;
  *) echo "usage: $0 up|down" >&2; exit 2 ;;
esac
