#!/usr/bin/env bash
# A single-node SLURM cluster on this host, for trying the sweep on a real scheduler and
# for the tests:
#
#   pipelines/sweep/slurm-local.sh install            Debian packages (slurm-wlm, munge)
#   pipelines/sweep/slurm-local.sh start [DIR]        start munged, slurmctld and slurmd
#   pipelines/sweep/slurm-local.sh status [DIR]       exit 0 when the cluster answers
#   pipelines/sweep/slurm-local.sh env [DIR]          print `export SLURM_CONF=...`
#   pipelines/sweep/slurm-local.sh stop [DIR]         cancel its jobs, stop it, remove DIR
#
# Everything (slurm.conf, munge key and socket, spool, state, logs, pid files) lives in
# DIR (default $SLURM_LOCAL_DIR, else /tmp/cellwall-slurm-UID); nothing under /etc is
# touched and no system service is started. The daemons talk over 127.0.0.1 only, on two
# free ports picked at start, and authenticate with a munge key made for DIR. The client
# commands (sbatch, squeue, ...) find this cluster through SLURM_CONF=DIR/slurm.conf.
# start and stop are idempotent. Needs root: slurmd starts the jobs as their users.
#
# No accounting database: AccountingStorageType=accounting_storage/none, and finished
# jobs stay visible to `squeue --states=all` for MinJobAge (1 hour), which is what
# snakemake-executor-plugin-slurm's squeue status path needs (see docs/sweeps.md).
set -uo pipefail

prog=slurm-local.sh
cmd=${1:-}
dir=${2:-${SLURM_LOCAL_DIR:-${TMPDIR:-/tmp}/cellwall-slurm-$(id -u)}}
marker=.cellwall-slurm-local

die() {
    echo "$prog: error: $*" >&2
    exit "${2:-1}"
}

usage() {
    echo "usage: pipelines/sweep/slurm-local.sh install|start|status|env|stop [DIR]" >&2
    exit 2
}

need() {
    local missing=()
    for b in munged mungekey slurmctld slurmd sbatch squeue scontrol sinfo; do
        command -v "$b" >/dev/null 2>&1 || [ -x "/usr/sbin/$b" ] || missing+=("$b")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    echo "$prog: missing ${missing[*]} (run: pipelines/sweep/slurm-local.sh install)" >&2
    return 1
}

install() {
    PATH=$PATH:/usr/sbin
    need 2>/dev/null && { echo "$prog: SLURM and munge are installed" >&2; return 0; }
    command -v apt-get >/dev/null 2>&1 || die "no apt-get: install slurm-wlm and munge by hand"
    [ "$(id -u)" -eq 0 ] || die "installing the packages needs root"
    apt-get update -qq || die "apt-get update failed"
    # --no-install-recommends keeps it to the daemons and the client commands
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        slurm-wlm munge >/dev/null || die "apt-get install slurm-wlm munge failed"
    need
}

# pid of a daemon from its pid file when the process is alive
alive() {
    local pid
    [ -f "$1" ] || return 1
    pid=$(cat "$1" 2>/dev/null) || return 1
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null && echo "$pid"
}

answers() {
    SLURM_CONF=$dir/slurm.conf timeout 10 scontrol ping 2>/dev/null | grep -q UP
}

status() {
    [ -f "$dir/$marker" ] || { echo "$prog: no cluster in $dir" >&2; return 3; }
    local ok=0 d
    for d in munged slurmctld slurmd; do
        if pid=$(alive "$dir/run/$d.pid"); then
            echo "$prog: $d running (pid $pid)" >&2
        else
            echo "$prog: $d not running" >&2
            ok=3
        fi
    done
    if [ "$ok" -eq 0 ] && answers; then
        SLURM_CONF=$dir/slurm.conf sinfo -h -o "$prog: partition %P, node %N: %T, %c cpus, %m MB" >&2
        return 0
    fi
    return 3
}

free_ports() {
    python3 - <<'PY'
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(" ".join(str(s.getsockname()[1]) for s in socks))
PY
}

write_conf() {
    local ports host hw cpus mem
    read -r -a ports <<<"$(free_ports)"
    host=$(hostname -s)
    hw=$(slurmd -C 2>/dev/null | head -1)
    cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$hw")
    mem=$(sed -n 's/.* RealMemory=\([0-9]*\).*/\1/p' <<<"$hw")
    cpus=${cpus:-$(nproc)}
    mem=${SLURM_LOCAL_MEM_MB:-${mem:-2048}}
    cat >"$dir/slurm.conf" <<EOF
# single-node test cluster written by pipelines/sweep/slurm-local.sh; daemons on 127.0.0.1
ClusterName=cellwall-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=$(id -un)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/socket/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
# start a submitted batch job at once (default: within 3 s); the test jobs are short
SchedulerParameters=sched_min_interval=100000,batch_sched_delay=0
# a job that names no memory gets 1 GB a core, not the whole node
DefMemPerCPU=1024
# finished jobs stay in squeue --states=all for an hour (the plugin's status path)
MinJobAge=3600
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
    PATH=$PATH:/usr/sbin
    need || exit 1
    [ "$(id -u)" -eq 0 ] || die "starting slurmd needs root"
    if [ -f "$dir/$marker" ] && status 2>/dev/null; then
        echo "$prog: already running in $dir" >&2
        echo "export SLURM_CONF=$dir/slurm.conf"
        return 0
    fi
    # a half-started or stale cluster from before: clear it first
    [ -f "$dir/$marker" ] && stop >/dev/null 2>&1
    [ -e "$dir" ] && [ -n "$(ls -A "$dir" 2>/dev/null)" ] && [ ! -f "$dir/$marker" ] \
        && die "$dir exists and is not a cluster folder of this script"
    mkdir -p "$dir" || die "cannot create $dir"
    dir=$(cd "$dir" && pwd)
    # munged wants its socket's folders open to every user (they must reach it)
    chmod 755 "$dir"
    : >"$dir/$marker"
    mkdir -p "$dir"/{munge,socket,state,spool,run,log}
    chmod 700 "$dir/munge"
    chmod 755 "$dir/socket"
    mungekey --create --keyfile="$dir/munge/munge.key" 2>"$dir/log/mungekey.log" \
        || die "mungekey failed: $(cat "$dir/log/mungekey.log")"
    munged --socket="$dir/socket/munge.socket" --key-file="$dir/munge/munge.key" \
        --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
        --seed-file="$dir/munge/munged.seed" --num-threads=2 \
        || die "munged did not start: $(tail -3 "$dir/log/munged.log" 2>/dev/null)"
    write_conf
    export SLURM_CONF=$dir/slurm.conf
    # -c: start from an empty job list (the state folder is new anyway)
    slurmctld -c -f "$SLURM_CONF" || die "slurmctld did not start: $(tail -3 "$dir/log/slurmctld.log")"
    slurmd -f "$SLURM_CONF" -N "$(hostname -s)" \
        || die "slurmd did not start: $(tail -3 "$dir/log/slurmd.log")"
    local t state
    for t in $(seq 1 60); do
        state=$(sinfo -h -o %T 2>/dev/null | head -1)
        case $state in
            idle | mixed | allocated) break ;;
        esac
        sleep 0.5
    done
    case $state in
        idle | mixed | allocated) ;;
        *)
            echo "$prog: the node did not come up (state '${state:-none}'); logs:" >&2
            tail -5 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2
            stop >/dev/null 2>&1
            exit 1
            ;;
    esac
    echo "$prog: cluster up in $dir (node $(hostname -s), $state)" >&2
    echo "export SLURM_CONF=$dir/slurm.conf"
}

# TERM a daemon, KILL it after 10 s
halt() {
    local pid t
    pid=$(alive "$1") || return 0
    kill "$pid" 2>/dev/null
    for t in $(seq 1 50); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.2
    done
    kill -9 "$pid" 2>/dev/null
}

stop() {
    PATH=$PATH:/usr/sbin
    if [ ! -f "$dir/$marker" ]; then
        [ -e "$dir" ] && die "$dir is not a cluster folder of this script; left alone"
        echo "$prog: no cluster in $dir" >&2
        return 0
    fi
    export SLURM_CONF=$dir/slurm.conf
    if alive "$dir/run/slurmctld.pid" >/dev/null; then
        local ids
        ids=$(timeout 10 squeue -h -o %i -t RUNNING,PENDING,COMPLETING 2>/dev/null)
        if [ -n "$ids" ]; then
            # shellcheck disable=SC2086
            timeout 10 scancel --full $ids 2>/dev/null
            for _ in $(seq 1 30); do
                [ -z "$(timeout 5 squeue -h -o %i -t RUNNING,COMPLETING 2>/dev/null)" ] && break
                sleep 0.5
            done
        fi
    fi
    halt "$dir/run/slurmd.pid"
    halt "$dir/run/slurmctld.pid"
    halt "$dir/run/munged.pid"
    # job step daemons left behind by a killed slurmd (none after a clean stop)
    local p
    for p in $(pgrep -x slurmstepd 2>/dev/null); do
        grep -qz "$dir" "/proc/$p/environ" 2>/dev/null && kill -9 "$p" 2>/dev/null
    done
    rm -rf "$dir"
    echo "$prog: stopped; removed $dir" >&2
}

case $cmd in
    install) install ;;
    start) start ;;
    status) status ;;
    env) [ -f "$dir/$marker" ] || die "no cluster in $dir" 3; echo "export SLURM_CONF=$dir/slurm.conf" ;;
    stop) stop ;;
    *) usage ;;
esac
