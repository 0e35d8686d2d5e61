#!/usr/bin/env bash
# Run the workflow through a real single-node SLURM cluster and check it against a local run.
#
# Stands up munged + slurmctld + slurmd on this machine (Debian's slurm-wlm and munge, installed
# if absent; no accounting database, so job states come from `squeue` with a long MinJobAge),
# runs the `ci` resolution of the workflow through snakemake-executor-plugin-slurm with
# profiles/slurm in one copy of the repository, checks that every job of a non-local rule (and
# at least one job of $CHUNK_RULE, if set) ran as a SLURM job that completed, runs the same
# targets locally with -c2 in a second copy (or takes a finished local run, $REFERENCE), and
# compares every output under results/ byte for byte. With INTERRUPT_AFTER=N it first
# interrupts the SLURM run once N jobs of $CHUNK_RULE have finished and runs it again, which must
# run only the jobs that had not finished. The cluster is shut down on exit, whatever happened.
#
# Needs root (apt-get, daemons). Usage: bash tests/cluster/run_slurm.sh
# Settings (environment, documented below): SNAKEMAKE, CHUNK_RULE, TARGETS, WORKFLOW_RESOLUTION,
#   LOCAL_CORES, STATUS_INIT_SECONDS, SLURMCTLD_PORT, SLURMD_PORT, REFERENCE, INTERRUPT_AFTER,
#   INTERRUPT_SIGNAL, KEEP_WORKDIR=1 (keep the work directory with both copies, logs and the cluster's logs).
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=${REPO:-$(cd "$HERE/../.." && pwd)}
# snakemake of the active environment, else of the one .ci/run creates in the clone (.venv/)
SNAKEMAKE=${SNAKEMAKE:-$(command -v snakemake || echo "$REPO/.venv/bin/snakemake")}
# The rule(s) (space-separated) whose jobs are the parameter-sweep chunks: each must have at
# least one job in the run, and all of them must be SLURM jobs.
CHUNK_RULE=${CHUNK_RULE:-}
TARGETS=${TARGETS:-all}
WORKFLOW_RESOLUTION=${WORKFLOW_RESOLUTION:-ci}
LOCAL_CORES=${LOCAL_CORES:-2}
# The plugin's default first status check comes 40 s after a submission (sized for busy
# clusters); a private one-node cluster answers at once.
STATUS_INIT_SECONDS=${STATUS_INIT_SECONDS:-5}
SLURMCTLD_PORT=${SLURMCTLD_PORT:-6817}
SLURMD_PORT=${SLURMD_PORT:-6818}
KEEP_WORKDIR=${KEEP_WORKDIR:-0}
# A directory (a clone of this repository) whose results/ already holds a finished local run of
# the same targets and resolution, e.g. CI's clone after its workflow stage. Empty: this script
# makes its own local run with -c$LOCAL_CORES in a second copy.
REFERENCE=${REFERENCE:-}
# 0: one SLURM run. N > 0: interrupt the SLURM run as Ctrl-C would (SIGINT to Snakemake, which
# cancels its queued and running SLURM jobs) once N jobs of the CHUNK_RULE rules have finished,
# then run the same command again. The second run must plan no job that finished in the first
# (every rule) and exactly the CHUNK_RULE jobs that did not; the checks below apply to it.
INTERRUPT_AFTER=${INTERRUPT_AFTER:-0}
# INT: as above. KILL: as when the login session is lost (SIGKILL: Snakemake cancels nothing and
# leaves its lock). The SLURM jobs it had submitted run on; the script waits until they have
# ended, runs `--unlock`, then the same command. Rows those jobs finished after the kill may be
# rerun or kept (both are right), so the second run must plan at most the CHUNK_RULE jobs that
# had not finished when Snakemake was killed, and none that had.
INTERRUPT_SIGNAL=${INTERRUPT_SIGNAL:-INT}
read -r -a TARGET_LIST <<<"$TARGETS"

T0=$SECONDS
phase() { printf '[run_slurm %4ds] %s\n' "$((SECONDS - T0))" "$*"; }
die() {
    printf '[run_slurm] FAILED: %s\n' "$*" >&2
    exit 1
}

[[ $(id -u) -eq 0 ]] || die "must run as root (installs packages, starts munged/slurmctld/slurmd)"
[[ -x $SNAKEMAKE ]] || die "snakemake not found: activate the project's environment (pip install -r requirements.txt), or set SNAKEMAKE=/path/to/snakemake"
[[ -f $REPO/Snakefile ]] || die "no Snakefile in REPO=$REPO"
[[ $INTERRUPT_AFTER =~ ^[0-9]+$ ]] || die "INTERRUPT_AFTER=$INTERRUPT_AFTER: not a count of jobs (0 = no interruption)"
[[ $INTERRUPT_AFTER -eq 0 || -n $CHUNK_RULE ]] ||
    die "INTERRUPT_AFTER=$INTERRUPT_AFTER counts jobs of CHUNK_RULE, which is empty: name the rule(s)"
[[ $INTERRUPT_SIGNAL == INT || $INTERRUPT_SIGNAL == KILL ]] ||
    die "INTERRUPT_SIGNAL=$INTERRUPT_SIGNAL: must be INT (Ctrl-C) or KILL (a lost login session)"
if pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null; then
    die "a slurmctld/slurmd is already running on this machine; not touching it"
fi

# --- 1. packages -------------------------------------------------------------------------------
install_packages() {
    local missing=0 tool
    for tool in munged mungekey slurmctld slurmd sbatch squeue sinfo scancel; do
        command -v "$tool" >/dev/null || missing=1
    done
    [[ $missing -eq 1 ]] || return 0
    phase "installing slurm-wlm and munge from Debian's packages"
    # Keep the packages' maintainer scripts from starting daemons (there may be no init system):
    # we start our own, with our own configuration, below.
    local policy=/usr/sbin/policy-rc.d added_policy=0
    if [[ ! -e $policy ]]; then
        printf '#!/bin/sh\nexit 101\n' >"$policy"
        chmod 755 "$policy"
        added_policy=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
    [[ $added_policy -eq 0 ]] || rm -f "$policy"
}
install_packages
phase "packages ready: $(slurmctld -V)"

# --- 2. a private cluster under one work directory ----------------------------------------------
WORK=$(mktemp -d /tmp/replicate-slurm.XXXXXX)
chmod 755 "$WORK"
STATE=$WORK/cluster
mkdir -p "$STATE"/{etc,log,ctld,spool}
mkdir -m 700 "$STATE/munge"
mkdir -m 755 "$STATE/run"
MUNGE_SOCKET=$STATE/run/munge.socket
# slurm.conf must sit at the default path: snakemake-executor-plugin-slurm-jobstep strips every
# SLURM_* variable but a few (SLURM_CONF among them) before its nested `srun`, which then finds
# no configuration elsewhere. We only write it if there is none, and remove it on exit.
export SLURM_CONF=/etc/slurm/slurm.conf
CONF_MARK="# Generated by tests/cluster/run_slurm.sh"
if [[ -e $SLURM_CONF ]] && ! head -n1 "$SLURM_CONF" | grep -qF "$CONF_MARK"; then
    die "$SLURM_CONF exists and is not ours; this script only runs on a machine without SLURM"
fi
mkdir -p "$(dirname "$SLURM_CONF")"
SLURMCTLD_PID=
SLURMD_PID=
STATUS=1

shutdown_cluster() {
    STATUS=$?
    set +e
    if [[ -n $SLURMCTLD_PID ]]; then
        scancel --user=root >/dev/null 2>&1
        for _ in $(seq 30); do
            [[ -z $(squeue -h -t running,completing,pending 2>/dev/null) ]] && break
            sleep 1
        done
    fi
    for pid in $SLURMD_PID $SLURMCTLD_PID; do
        kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null
    done
    if [[ -S $MUNGE_SOCKET ]]; then
        munged --socket="$MUNGE_SOCKET" --stop >/dev/null 2>&1
    fi
    if [[ -e $SLURM_CONF ]] && head -n1 "$SLURM_CONF" | grep -qF "$CONF_MARK"; then
        cp "$SLURM_CONF" "$STATE/etc/slurm.conf"
        rm -f "$SLURM_CONF"
    fi
    if [[ $STATUS -eq 0 && $KEEP_WORKDIR != 1 ]]; then
        rm -rf "$WORK"
    else
        printf '[run_slurm] work directory kept: %s\n' "$WORK" >&2
    fi
    printf '[run_slurm] cluster shut down; total %ds; exit %d\n' "$((SECONDS - T0))" "$STATUS"
    exit "$STATUS"
}
trap shutdown_cluster EXIT

phase "starting munged"
mungekey --create --keyfile="$STATE/munge/munge.key"
munged --socket="$MUNGE_SOCKET" --key-file="$STATE/munge/munge.key" \
    --log-file="$STATE/log/munged.log" --pid-file="$STATE/run/munged.pid" \
    --seed-file="$STATE/munge/munged.seed"
munge -S "$MUNGE_SOCKET" -n | unmunge -S "$MUNGE_SOCKET" >/dev/null ||
    die "munge cannot encode/decode a credential (see $STATE/log/munged.log)"

HOST=$(hostname -s)
# The node's topology as slurmd itself detects it (CPUs, sockets, cores, threads); memory is
# the machine's total less a margin for the OS, so the node is never drained for having less.
NODE_TOPOLOGY=$(slurmd -C | head -n1 | sed -e 's/^NodeName=[^ ]* //' -e 's/ *RealMemory=[0-9]*//')
TOTAL_MB=$(free -m | awk '/^Mem:/ {print $2}')
MARGIN_MB=$((TOTAL_MB / 10 > 1024 ? TOTAL_MB / 10 : 1024))
REAL_MB=$((TOTAL_MB - MARGIN_MB))

cat >"$SLURM_CONF" <<EOF
$CONF_MARK: one node, no accounting, no cgroups, no systemd.
ClusterName=replicate
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$SLURMCTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/run/slurmctld.pid
SlurmdPidFile=$STATE/run/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobContainerType=job_container/none
MpiDefault=none
SwitchType=switch/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# Finished jobs stay visible to squeue for an hour: without an accounting database this is
# how the plugin (--slurm-status-command squeue) learns that a job completed.
MinJobAge=3600
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
SlurmdTimeout=300
InactiveLimit=0
KillWait=10
Waittime=0
NodeName=$HOST NodeAddr=127.0.0.1 $NODE_TOPOLOGY RealMemory=$REAL_MB State=UNKNOWN
PartitionName=main Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF

phase "starting slurmctld and slurmd (node $HOST: $NODE_TOPOLOGY RealMemory=$REAL_MB)"
slurmctld -D -i -f "$SLURM_CONF" >"$STATE/log/slurmctld.stderr" 2>&1 &
SLURMCTLD_PID=$!
slurmd -D -f "$SLURM_CONF" >"$STATE/log/slurmd.stderr" 2>&1 &
SLURMD_PID=$!

node_state=
for _ in $(seq 60); do
    node_state=$(sinfo -h -N -n "$HOST" -o '%T' 2>/dev/null || true)
    [[ $node_state == idle ]] && break
    kill -0 "$SLURMCTLD_PID" 2>/dev/null || die "slurmctld died: $(tail -n5 "$STATE/log/slurmctld.log")"
    kill -0 "$SLURMD_PID" 2>/dev/null || die "slurmd died: $(tail -n5 "$STATE/log/slurmd.log")"
    sleep 1
done
[[ $node_state == idle ]] || die "node $HOST not idle after 60 s (state '$node_state')"
phase "cluster up: $(sinfo -h -o '%P %a %D %T %c cpus %m MB')"

# --- 3. two copies of the repository ------------------------------------------------------------
copy_repo() {
    # Tracked and not-ignored files only: no results/, logs/ or .snakemake/ of earlier runs.
    mkdir -p "$1"
    (cd "$REPO" && git ls-files -z --cached --others --exclude-standard |
        while IFS= read -r -d '' f; do [[ -e $f ]] && printf '%s\0' "$f"; done |
        tar --null -T - -cf -) | tar -xf - -C "$1"
}
copy_repo "$WORK/slurm"
[[ -n $REFERENCE ]] || copy_repo "$WORK/local"

# --- 4. the workflow through SLURM --------------------------------------------------------------
run_cluster() {
    # Each copy imports its own package source (and keeps its own numba cache). `exec`, so that
    # $! of a background call is Snakemake itself (the interruption signals it).
    cd "$WORK/slurm" && PYTHONPATH=$WORK/slurm/src${PYTHONPATH:+:$PYTHONPATH} exec "$SNAKEMAKE" \
        "${TARGET_LIST[@]}" --profile profiles/slurm --config resolution="$WORKFLOW_RESOLUTION" \
        --slurm-status-command squeue --slurm-no-account \
        --slurm-init-seconds-before-status-checks "$STATUS_INIT_SECONDS" \
        --slurm-keep-successful-logs "$@"
}
finished_chunks() {
    # "Finished jobid: 7 (Rule: map_row)" lines of Snakemake's log, for the CHUNK_RULE rules
    local n=0 rule
    for rule in $CHUNK_RULE; do
        n=$((n + $(grep -c "^Finished jobid: [0-9]* (Rule: $rule)\$" "$1" || true)))
    done
    echo "$n"
}

INTERRUPTED_LOG=
if [[ $INTERRUPT_AFTER -gt 0 ]]; then
    INTERRUPTED_LOG=$WORK/slurm_run_interrupted.log
    phase "running '$TARGETS' (resolution=$WORKFLOW_RESOLUTION) through SLURM, SIG$INTERRUPT_SIGNAL after $INTERRUPT_AFTER $CHUNK_RULE job(s)"
    # Job control on for this one job: a background job of a script ignores SIGINT otherwise.
    set -m
    (run_cluster) >"$INTERRUPTED_LOG" 2>&1 &
    snakemake_pid=$!
    set +m
    while kill -0 "$snakemake_pid" 2>/dev/null; do
        if [[ $(finished_chunks "$INTERRUPTED_LOG") -ge $INTERRUPT_AFTER ]]; then
            kill -"$INTERRUPT_SIGNAL" "$snakemake_pid"
            break
        fi
        sleep 1
    done
    set +e
    wait "$snakemake_pid"
    rc=$?
    set -e
    n_done=$(finished_chunks "$INTERRUPTED_LOG")
    [[ $rc -ne 0 ]] || die "the SLURM run ended (exit 0) before it could be interrupted ($n_done $CHUNK_RULE jobs): lower INTERRUPT_AFTER"
    [[ $n_done -ge $INTERRUPT_AFTER ]] || {
        tail -n 60 "$INTERRUPTED_LOG" >&2
        die "the SLURM run failed (exit $rc) before $INTERRUPT_AFTER $CHUNK_RULE jobs finished (log $INTERRUPTED_LOG)"
    }
    if [[ $INTERRUPT_SIGNAL == INT ]]; then
        # Snakemake cancels its SLURM jobs when interrupted; what is still queued or running
        # would race the second run for the same outputs.
        left=$(squeue -h -t running,pending,completing -o '%i %T')
        [[ -z $left ]] || die "SLURM jobs still active after the interrupted Snakemake exited: $left"
        phase "interrupted (Snakemake exit $rc) after $n_done $CHUNK_RULE job(s) had finished; no SLURM job left active"
    else
        orphans=$(squeue -h -t running,pending,completing -o '%i' | wc -l)
        phase "killed (exit $rc) after $n_done $CHUNK_RULE job(s) had finished; waiting for its $orphans SLURM job(s) still queued or running"
        while [[ -n $(squeue -h -t running,pending,completing) ]]; do sleep 2; done
        set +e
        (run_cluster --unlock) >"$WORK/slurm_unlock.log" 2>&1
        rc=$?
        set -e
        [[ $rc -eq 0 ]] || die "snakemake --unlock exited $rc (log $WORK/slurm_unlock.log)"
        phase "its SLURM jobs ended: $(squeue -h -t all -o '%T' | sort | uniq -c | xargs); unlocked"
    fi
fi

phase "running '$TARGETS' (resolution=$WORKFLOW_RESOLUTION) through SLURM"
set +e
(run_cluster) >"$WORK/slurm_run.log" 2>&1
rc=$?
set -e
if [[ $rc -ne 0 ]]; then
    tail -n 60 "$WORK/slurm_run.log" >&2
    die "snakemake through SLURM exited $rc (log $WORK/slurm_run.log)"
fi
phase "SLURM run finished"

# --- 5. did every job of a non-local rule run as a SLURM job? -----------------------------------
squeue -h -t all -o '%i|%T|%k' >"$WORK/squeue.txt"
CHUNK_RULE=$CHUNK_RULE INTERRUPT_SIGNAL=$INTERRUPT_SIGNAL SLURM_LOGS="$WORK/slurm/.snakemake/slurm_logs" \
    python3 - "$WORK/slurm_run.log" "$WORK/squeue.txt" ${INTERRUPTED_LOG:+"$INTERRUPTED_LOG"} <<'PY'
import os, re, sys
from collections import Counter
from pathlib import Path


def parse_log(path):
    """Snakemake's log: {jobid: rule}, the local jobs, {jobid: SLURM jobid}, {jobid: outputs},
    the finished jobs and the planned jobs per rule ("Job stats" table at the start)."""
    log = Path(path).read_text().splitlines()
    rule_of, local, submitted, outputs, finished = {}, set(), {}, {}, set()
    header = None
    for line in log:
        m = re.match(r"^(local)?(?:rule|checkpoint) (\S+):$", line.strip())
        if m:
            header = (m.group(2), bool(m.group(1)), [])
            continue
        m = re.match(r"^output: (.*)$", line.strip())
        if m and header:
            header[2].extend(m.group(1).split(", "))
            continue
        m = re.match(r"^jobid: (\d+)$", line.strip())
        if m and header:
            rule_of[m.group(1)] = header[0]
            outputs[m.group(1)] = header[2]
            if header[1]:
                local.add(m.group(1))
            header = None
            continue
        m = re.search(r"Job (\d+) has been submitted with SLURM jobid (\d+)", line)
        if m:
            submitted[m.group(1)] = m.group(2)
        m = re.match(r"^Finished jobid: (\d+) ", line.strip())
        if m:
            finished.add(m.group(1))
    planned = Counter()
    # a checkpoint's dependents (the basin figures, one per frequency the basins job finds) are
    # added to the DAG when it has run: they are not in the first "Job stats" table
    planned_later = any("DAG of jobs will be updated after completion" in line for line in log)
    if "Job stats:" in log:
        for line in log[log.index("Job stats:") + 3:]:
            fields = line.split()
            if len(fields) != 2 or fields[0] == "total":
                break
            planned[fields[0]] = int(fields[1])
    return rule_of, local, submitted, outputs, finished, planned, planned_later


rule_of, local, submitted, outputs, _, planned, planned_later = parse_log(sys.argv[1])
squeue = {}
for line in Path(sys.argv[2]).read_text().splitlines():
    jobid, state, comment = line.split("|", 2)
    squeue[jobid] = (state, comment)
chunk_rules = os.environ.get("CHUNK_RULE", "").split()
# a second run after a SIGKILL may have no CHUNK_RULE job left: its SLURM jobs finished them
killed = len(sys.argv) > 3 and os.environ.get("INTERRUPT_SIGNAL") == "KILL"

resume_problems = []
if len(sys.argv) > 3:
    # The interrupted run: nothing that finished there may run again, and every CHUNK_RULE job
    # that did not finish must.
    rule_1, _, _, outputs_1, finished_1, planned_1, _ = parse_log(sys.argv[3])
    done_outputs = {f for job in finished_1 for f in outputs_1[job]}
    for job, rule in rule_of.items():
        again = done_outputs.intersection(outputs[job])
        if again:
            resume_problems.append(f"job {job} ({rule}) reruns output(s) the interrupted run finished: {sorted(again)}")
    # after a SIGKILL, jobs that finished on SLURM after it may be kept (at most) or rerun
    for chunk in chunk_rules:
        done = sum(1 for job in finished_1 if rule_1[job] == chunk)
        left = planned_1[chunk] - done
        if planned[chunk] > left or (planned[chunk] < left and not killed):
            resume_problems.append(f"{chunk}: {planned_1[chunk]} jobs planned, {done} finished before the "
                                   f"interruption, but the second run plans {planned[chunk]}, not "
                                   f"{'at most ' if killed else ''}{left}")
        print(f"resumed: {chunk}: {planned_1[chunk]} jobs planned, {done} finished before the interruption, "
              f"{planned[chunk]} run after it")

problems = list(resume_problems)
if not rule_of:
    problems.append("no jobs found in the SLURM run's log (nothing to do?)")
per_rule = Counter()
per_rule_slurm = Counter()
for job, rule in sorted(rule_of.items(), key=lambda kv: int(kv[0])):
    per_rule[rule] += 1
    slurm_id = submitted.get(job)
    if job in local:
        if slurm_id:
            problems.append(f"local job {job} ({rule}) was submitted to SLURM")
        continue
    if not slurm_id:
        problems.append(f"job {job} of rule {rule} was not submitted to SLURM")
        continue
    state, comment = squeue.get(slurm_id, ("<not in squeue>", ""))
    if state != "COMPLETED":
        problems.append(f"SLURM job {slurm_id} (rule {rule}) is {state}, not COMPLETED")
    if not re.match(rf"rule_{re.escape(rule)}(_wildcards_|$)", comment):
        problems.append(f"SLURM job {slurm_id} has comment {comment!r}, expected rule_{rule}")
    logs = list(Path(os.environ["SLURM_LOGS"]).glob(f"rule_{rule}/**/{slurm_id}.log"))
    if not logs:
        problems.append(f"no SLURM log file for job {slurm_id} (rule {rule})")
    per_rule_slurm[rule] += 1

unplanned = sorted(set(per_rule) - set(planned))
if any(planned[rule] != per_rule[rule] for rule in planned) or (unplanned and not planned_later):
    problems.append(f"jobs planned {dict(planned)} differ from jobs run {dict(per_rule)}")
elif unplanned:
    print(f"added after a checkpoint ran (not in the first plan): "
          + ", ".join(f"{rule} {per_rule[rule]}" for rule in unplanned))
for chunk in chunk_rules:
    if per_rule[chunk] == 0:
        if not killed:
            problems.append(f"CHUNK_RULE {chunk} had no jobs in this run")
    elif per_rule_slurm[chunk] != per_rule[chunk]:
        problems.append(f"only {per_rule_slurm[chunk]} of {per_rule[chunk]} {chunk} jobs ran on SLURM")

print(f"{'rule':<32} {'jobs':>5} {'SLURM jobs (COMPLETED)':>24}")
for rule in sorted(per_rule):
    print(f"{rule:<32} {per_rule[rule]:>5} {per_rule_slurm[rule]:>24}")
if problems:
    print("\n".join(problems), file=sys.stderr)
    sys.exit(1)
print(f"all {sum(per_rule_slurm.values())} non-local jobs ran as completed SLURM jobs; "
      f"{len(local)} local job(s)")
PY
phase "SLURM job check passed"

# --- 6. the same targets locally, then byte-for-byte comparison ---------------------------------
if [[ -n $REFERENCE ]]; then
    REF_DIR=$REFERENCE
    phase "comparing results/ with the finished local run in $REF_DIR"
else
    REF_DIR=$WORK/local
    phase "running '$TARGETS' locally with -c$LOCAL_CORES"
    set +e
    (
        cd "$REF_DIR"
        PYTHONPATH=$REF_DIR/src${PYTHONPATH:+:$PYTHONPATH} "$SNAKEMAKE" \
            "${TARGET_LIST[@]}" -c"$LOCAL_CORES" --config resolution="$WORKFLOW_RESOLUTION"
    ) >"$WORK/local_run.log" 2>&1
    rc=$?
    set -e
    if [[ $rc -ne 0 ]]; then
        tail -n 60 "$WORK/local_run.log" >&2
        die "local snakemake exited $rc (log $WORK/local_run.log)"
    fi
    phase "local run finished; comparing results/"
fi

checksums() { (cd "$1" && find results -type f -print0 | sort -z | xargs -0 -r sha256sum); }
checksums "$WORK/slurm" >"$WORK/slurm.sha256"
checksums "$REF_DIR" >"$WORK/local.sha256"
n_files=$(wc -l <"$WORK/slurm.sha256")
[[ $n_files -gt 0 ]] || die "the SLURM run wrote no files under results/"
if [[ -n $REFERENCE ]]; then
    # The reference may hold more than these targets (e.g. CI's report.html): name those files,
    # then compare every file the SLURM run wrote.
    ref_only=$(join -v2 -1 2 -2 2 <(sort -k2 "$WORK/slurm.sha256") <(sort -k2 "$WORK/local.sha256") | cut -d' ' -f1)
    [[ -z $ref_only ]] || echo "[run_slurm] only in the reference (not compared): ${ref_only//$'\n'/ }"
    join -1 2 -2 2 <(sort -k2 "$WORK/slurm.sha256") <(sort -k2 "$WORK/local.sha256") |
        awk '{print $3 "  " $1}' | sort -k2 >"$WORK/local.sha256.common"
    mv "$WORK/local.sha256.common" "$WORK/local.sha256"
fi
if ! diff -u "$WORK/local.sha256" "$WORK/slurm.sha256" >"$WORK/results.diff"; then
    cat "$WORK/results.diff" >&2
    die "outputs differ between the local run ($REF_DIR) and the SLURM run (sha256 above; - local, + SLURM)"
fi
phase "all $n_files output files under results/ are bitwise identical (SLURM vs local run)"
