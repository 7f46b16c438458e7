#!/usr/bin/env bash
# ci/slurm-up.sh: a single-node Slurm cluster on this machine, for the Slurm integration test
# (ci/slurm-test.sh). Installs Debian's slurm-wlm and munge with apt-get when they are missing,
# writes a one-node slurm.conf, starts munged, slurmctld and slurmd directly (no systemd) and
# checks them with sinfo and `srun hostname`. Any step that fails stops the script with the
# reason and the tail of the daemon logs: CI fails, it never skips.
#
#   ci/slurm-up.sh          # install (if needed), configure, start, smoke-test
#   ci/slurm-up.sh stop     # stop slurmd, slurmctld and munged by their PID files
#
# Needs root. Rerunning it reinstalls nothing and starts only daemons that are not running.
# Environment: SLURM_NODE (default `hostname -s`), SLURM_CPUS (default `nproc`),
# SLURM_CONF (default /etc/slurm/slurm.conf).
set -euo pipefail

NODE=${SLURM_NODE:-$(hostname -s)}
CPUS=${SLURM_CPUS:-$(nproc)}
CONF=${SLURM_CONF:-/etc/slurm/slurm.conf}
RUN=/run/slurm         # PID files of slurmctld and slurmd
MUNGE_RUN=/run/munge   # munged's socket and PID file (where libmunge looks)
LOGS=/var/log/slurm

say() { echo "slurm-up: $*"; }
fail() {
  echo "slurm-up: FAILED: $*" >&2
  for f in "$LOGS/slurmctld.log" "$LOGS/slurmd.log" /var/log/munge/munged.log; do
    [ -f "$f" ] && { echo "--- last lines of $f" >&2; tail -n 20 "$f" >&2; }
  done
  exit 1
}
# A daemon runs when its PID file names a live process of that daemon's name (a stale PID file
# left by a reboot can name a reused PID of another process).
running() {
  [ -f "$1" ] || return 1
  local pid name; pid=$(cat "$1"); name=$(basename "$1" .pid)
  kill -0 "$pid" 2>/dev/null && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ]
}

stop_one() {  # stop_one NAME PIDFILE
  if running "$2"; then
    local pid; pid=$(cat "$2")
    kill "$pid"
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    say "stopped $1 (pid $pid)"
  else
    say "$1 not running"
  fi
}
if [ "${1:-}" = stop ]; then
  stop_one slurmd "$RUN/slurmd.pid"
  stop_one slurmctld "$RUN/slurmctld.pid"
  stop_one munged "$MUNGE_RUN/munged.pid"
  exit 0
fi

[ "$(id -u)" = 0 ] || fail "needs root (it installs packages and starts daemons)"

# 1. Packages. The package lists of a fresh machine may be stale: update once and retry.
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurm-wlm munge (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  if ! apt-get install -y -q --no-install-recommends slurm-wlm munge >/tmp/slurm-up-apt.log 2>&1; then
    say "install failed; apt-get update and retry"
    apt-get update -q >>/tmp/slurm-up-apt.log 2>&1 || true
    apt-get install -y -q --no-install-recommends slurm-wlm munge >>/tmp/slurm-up-apt.log 2>&1 \
      || { tail -n 20 /tmp/slurm-up-apt.log >&2; fail "apt-get install slurm-wlm munge failed (log: /tmp/slurm-up-apt.log)"; }
  fi
fi
for b in slurmctld slurmd munged sbatch squeue scontrol sinfo srun; do
  command -v "$b" >/dev/null || fail "$b not found after installing slurm-wlm and munge"
done

# 2. The munge key (every node of a real cluster shares one) with the permissions munged wants.
if [ ! -s /etc/munge/munge.key ]; then
  say "creating the munge key"
  if command -v mungekey >/dev/null; then mungekey --create --force
  else dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none; fi
fi
install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
install -d -o munge -g munge -m 0755 "$MUNGE_RUN"
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key

# 3. State and log directories (slurmctld runs as user slurm, slurmd as root).
install -d -o slurm -g slurm -m 0755 /var/spool/slurmctld "$LOGS" "$RUN"
install -d -o root -g root -m 0755 /var/spool/slurmd

# 4. slurm.conf: one node, one partition, no cgroups (proctrack/linuxproc, task/none: a task sees
#    every core, so armlab's --jobs must be paired with --cpus-per-task), no accounting daemon
#    (task exit codes are read from scontrol and the job-completion text log). RealMemory is what
#    slurmd -C reports less a margin, so the node is not drained for "Low RealMemory".
mem_reported=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
[ -n "$mem_reported" ] || fail "slurmd -C reports no RealMemory"
MEM=$(( mem_reported > 1024 ? mem_reported - 512 : mem_reported ))
tmp=$(mktemp)
cat >"$tmp" <<EOF
# Written by armlab's ci/slurm-up.sh: a single-node test cluster.
ClusterName=armlab-ci
SlurmctldHost=$NODE
SlurmUser=slurm
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$LOGS/jobcomp.log
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
SlurmctldPidFile=$RUN/slurmctld.pid
SlurmdPidFile=$RUN/slurmd.pid
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=$LOGS/slurmctld.log
SlurmdLogFile=$LOGS/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
MinJobAge=300
KillWait=10
Waittime=0
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
changed=0
if ! cmp -s "$tmp" "$CONF"; then
  install -D -m 0644 "$tmp" "$CONF"; changed=1; say "wrote $CONF"
fi
rm -f "$tmp"

# 5. munged, as user munge like the packaged service.
if ! running "$MUNGE_RUN/munged.pid"; then
  say "starting munged"
  su -s /bin/sh munge -c "/usr/sbin/munged --pid-file=$MUNGE_RUN/munged.pid" || fail "munged does not start"
  for _ in $(seq 50); do [ -S "$MUNGE_RUN/munge.socket.2" ] && break; sleep 0.1; done
fi
munge -n | unmunge >/dev/null || fail "munge round trip fails (munge -n | unmunge)"

# 6. slurmctld, then slurmd; a changed config is reread by running daemons.
if ! running "$RUN/slurmctld.pid"; then
  say "starting slurmctld"; /usr/sbin/slurmctld || fail "slurmctld does not start"
elif [ "$changed" = 1 ]; then
  scontrol reconfigure || fail "scontrol reconfigure"
fi
if ! running "$RUN/slurmd.pid"; then
  say "starting slurmd"; /usr/sbin/slurmd || fail "slurmd does not start"
fi

# 7. The node must come up (idle, or busy with earlier jobs); a drained node is resumed once.
state=""
for _ in $(seq 60); do
  state=$(sinfo -h -n "$NODE" -o %T 2>/dev/null | head -n 1 || true)
  case "$state" in idle*|mix*|alloc*) break ;; esac
  case "$state" in drain*|down*) scontrol update NodeName="$NODE" State=RESUME 2>/dev/null || true ;; esac
  sleep 1
done
case "$state" in
  idle*|mix*|alloc*) ;;
  *) fail "node $NODE is not up after 60 s (sinfo state '${state:-none}')" ;;
esac
sinfo
out=$(timeout 60 srun -N1 -n1 hostname) || fail "srun hostname fails"
say "srun hostname -> $out"
say "ok: cluster armlab-ci, node $NODE, $CPUS CPUs"
