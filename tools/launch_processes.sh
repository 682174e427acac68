# shellcheck shell=bash
# The process primitives of the launcher (tools/launch.sh, which sources this file): whether a process runs,
# sleeping without a fork, the clock, stopping every process within the run's bounds, signalling a role's
# process group, the launcher's own files, and how a process ended. They read and write launch.sh's
# run_pids, run_groups and participant_roles.

# True while process $1 runs; an exited child not yet waited for (a zombie) counts as ended.
# Read without starting a process: the launcher polls its three processes 20 times a second for the whole
# run, and a fork and exec per look (a sed in a command substitution) took a third of one of two cores from
# the simulation.
alive() {
    local stat
    { read -r stat <"/proc/$1/stat"; } 2>/dev/null || return 1
    stat=${stat##*) } # the state follows the command name, which may hold blanks and parentheses
    [ -n "$stat" ] && [ "${stat%% *}" != Z ]
}

# Sleeps $1 seconds with the launcher's stderr closed: bash reaps a child that died meanwhile and, for one
# killed by a signal, prints "line N: PID Killed  command" on its own stderr, which would come between the
# launcher's sentences. The launcher names every process that ended, and how, itself. (The waits below are
# redirected for the same reason.)
# It waits in `read -t` on a pipe that never has data (this shell holds its only writer), not in sleep(1),
# for the same reason as alive(): no process per nap.
exec {nap_fd}<> <(:)
nap() {
    read -r -t "$1" -u "$nap_fd" _ || true
} 2>/dev/null

# Sets the variable named $1 to the milliseconds on the wall clock (EPOCHREALTIME, bash 5): the launcher's
# deadlines hold under load, where a loop of short sleeps can take far longer than its count of iterations
# says. Without a command substitution, which would fork a process per look (the loops below look 20 times
# a second), and without `read`, so that the stop trap may use it.
clock_ms() {
    local t=${EPOCHREALTIME/[.,]/}
    printf -v "$1" '%d' $((t / 1000))
}

# Stops the processes still running: `grace` seconds to exit by themselves, then SIGTERM (with SIGCONT, for a
# stopped process; SIGKILL for a participant whose coupler is gone), SIGKILL at 4.5 s, so that everything is
# gone within the 5 s the launcher promises.
stop_all() {
    local grace=$1 role start now termed=0 elapsed
    clock_ms start
    while true; do
        local any=0
        # A rank that failed: the rest of its participant is stopped as soon as mpirun has said which.
        watch_ranks
        for role in "${!run_pids[@]}"; do
            if alive "${run_pids[$role]}"; then any=1; fi
        done
        [ "$any" = 1 ] || break
        clock_ms now
        elapsed=$((now - start))
        [ "$elapsed" -lt 4500 ] || break
        if [ "$termed" = 0 ] && [ "$elapsed" -ge $((grace * 1000)) ]; then
            termed=1
            # A participant whose coupler is gone has nothing left to finish (checkpoints are the coupler's
            # to ask for) and would only sit out the grace a stop signal gives it: it is killed. The rest get
            # SIGTERM (with SIGCONT, for a stopped process).
            local coupler_gone=1
            if [ -n "${run_pids[coupler]:-}" ] && alive "${run_pids[coupler]}"; then coupler_gone=0; fi
            for role in "${!run_pids[@]}"; do
                if alive "${run_pids[$role]}"; then
                    if [ "$role" != coupler ] && [ "$coupler_gone" = 1 ]; then
                        signal_role KILL "$role"
                    else
                        signal_role TERM "$role"
                        signal_role CONT "$role"
                    fi
                fi
            done
        fi
        nap 0.05
    done
    local killed=0
    for role in "${!run_pids[@]}"; do
        if alive "${run_pids[$role]}"; then
            signal_role KILL "$role"
            say "$role did not stop within 4.5 s: killed"
            killed=1
        fi
    done
    # A killed process is gone only once the kernel has run it again, which on a loaded machine can take a
    # while: wait for that (2 s at most), so that the launcher does not exit before what it killed.
    clock_ms start
    while [ "$killed" = 1 ]; do
        killed=0
        for role in "${!run_pids[@]}"; do
            if alive "${run_pids[$role]}"; then killed=1; fi
        done
        clock_ms now
        [ $((now - start)) -lt 2000 ] || break
        [ "$killed" = 0 ] || nap 0.01
    done
    sweep_groups
}

# Sends signal $1 to role $2: to a participant's whole process group and, on several MPI ranks, to each
# rank's group (Open MPI gives each a group of its own); to the coupler alone (it shares the launcher's group,
# which a terminal's Ctrl-C reaches).
signal_role() {
    if [ "$2" != coupler ] && [ -n "${run_groups[$2]:-}" ]; then
        kill "-$1" -- "-${run_groups[$2]}" 2>/dev/null || true
        signal_ranks "$1" "$2"
    else
        kill "-$1" "${run_pids[$2]}" 2>/dev/null || true
    fi
}

# Sends signal $1 to the process group of each rank of role $2 that is still in the participant's session
# (setsid made it; a rank's pid reused since by another process is not).
signal_ranks() {
    local pair pid line fields
    for pair in ${run_rank_pids[$2]:-}; do
        pid=${pair%%:*}
        { read -r line <"/proc/$pid/stat"; } 2>/dev/null || continue
        read -r -a fields <<<"${line##*) }" # state, ppid, pgrp, session, ...
        [ "${fields[3]:-}" = "${run_groups[$2]}" ] || continue
        kill "-$1" -- "-${fields[2]}" 2>/dev/null || kill "-$1" "$pid" 2>/dev/null || true
    done
}

# Kills what is left in the participants' process groups once the participants themselves are gone: the
# children a wrapper script started and did not take along, and the ranks mpirun left behind.
sweep_groups() {
    local role
    for role in "${!run_groups[@]}"; do
        if [ -z "${run_pids[$role]:-}" ] || ! alive "${run_pids[$role]}"; then
            kill -KILL -- "-${run_groups[$role]}" 2>/dev/null || true
            signal_ranks KILL "$role"
        fi
    done
}

# Writes $2 to the launcher's own file $1 (appending when $3 = append). A full or read-only disk stops the run,
# everything started so far, with one sentence naming the file: under set -e the failed write would end the
# launcher at once and leave the processes it started behind.
write_launcher_file() {
    local file=$1 text=$2 reason
    if [ "${3:-}" = append ]; then
        reason=$({ printf '%s' "$text" >>"$file"; } 2>&1) && return 0
    else
        reason=$({ printf '%s' "$text" >"$file"; } 2>&1) && return 0
    fi
    say "cannot write $file (${reason##*: }); stopping the run"
    stop_all 0
    exit 1
}

describe_status() {
    local status=$1
    if [ "$status" -gt 128 ]; then
        local sig
        sig=$(kill -l $((status - 128)) 2>/dev/null || echo "?")
        echo "status $status (killed by signal $((status - 128)), SIG$sig)"
    else
        echo "status $status"
    fi
}

# Sets wait_result to the exit status of `role` if it ends within `seconds` (and forgets it), else to
# "running". (Not a $(...) function: a subshell cannot wait for the launcher's children.)
wait_result=""
wait_exit() {
    local role=$1 seconds=$2 pid=${run_pids[$1]} status=0 start now
    clock_ms start
    now=$start
    while alive "$pid" && [ $((now - start)) -lt $((seconds * 1000)) ]; do
        nap 0.05
        clock_ms now
    done
    if alive "$pid"; then
        wait_result=running
        return 0
    fi
    wait "$pid" 2>/dev/null || status=$?
    unset "run_pids[$role]"
    wait_result=$status
}

# The trap of INT, TERM and HUP (a closed terminal), with the signal's number: the launcher then exits with
# 128 + that number.
stop_signal_number=0
stop_signal_ms=0
