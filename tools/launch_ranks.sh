# shellcheck shell=bash
# A participant on several MPI ranks (the fluid with [fluid] ranks > 1; docs/running.md, "The fluid on
# several ranks"), the launcher's side (tools/launch.sh sources this file): the words of mpirun put before the
# participant's command, the ranks found among mpirun's children, and a rank that dies while the others run,
# named from mpirun's own message. They read and write launch.sh's run_pids and run_dir.

# The ranks asked for, by role (only roles on more than one), and the ranks' pids found so far, "PID:RANK"
# blank-separated. Open MPI 4.1 puts every rank in a process group of its own: signal_role and sweep_groups
# reach them through this list, since mpirun's group holds mpirun alone.
declare -A run_rank_count=()
declare -A run_rank_pids=()
# A rank that ended while mpirun ran (the role, the rank, its pid, when), and whether the launcher has then
# stopped that participant itself. mpirun (Open MPI 4.1) says which rank failed and how once it has stopped
# the others, 1 to 2 s later (capsim's fluid takes SIGTERM as a stop signal, so it waits for its SIGKILL), and
# then takes 1 to 2 s more to end: waiting for it would break the 5 s in which every process is gone.
rank_death_role="" rank_death_rank="" rank_death_pid="" rank_death_ms=0
rank_fault=""
# How the failed rank ended, for the launcher's last lines (rank_end_text).
rank_text=""

# Sets the array named $2 to the words that start the command of role $1 on $3 ranks: mpirun (CAPSIM_MPIRUN,
# split at blanks, else mpirun) with one rank per slot whatever the cores (--oversubscribe, no binding: the
# ranks share the cores with the coupler and the membrane), every output line tagged with its rank, and the
# OpenMP settings passed on to ranks on other hosts. Open MPI refuses root without --allow-run-as-root.
mpirun_words() {
    local -n words=$2 # the caller's array (a name of its own here, which the caller's cannot shadow)
    local ranks=$3 runner=()
    read -r -a runner <<<"${CAPSIM_MPIRUN:-mpirun}"
    [ "${#runner[@]}" -gt 0 ] || runner=(mpirun)
    if ! command -v "${runner[0]}" >/dev/null; then
        say "the $1 runs on $ranks MPI ranks (fluid.ranks), and there is no '${runner[0]}' to start them with: install Open MPI (apt-get install openmpi-bin) or name an mpirun in CAPSIM_MPIRUN; stopping the run"
        stop_all 0
        exit 1
    fi
    words=("${runner[@]}" -np "$ranks" --oversubscribe --bind-to none --tag-output)
    [ "$EUID" != 0 ] || words+=(--allow-run-as-root)
    words+=(-x OMP_WAIT_POLICY)
    [ -z "${OMP_NUM_THREADS:-}" ] || words+=(-x OMP_NUM_THREADS)
}

# Adds the ranks of role $1 that mpirun has started since the last look (its children whose environment
# names their rank: a child that has not yet run the program has mpirun's) to run_rank_pids, and writes
# RUN/<role>.ranks ("RANK PID" lines) once all are there. Reads /proc only, no process started: it runs at
# every look of the follow loop until the ranks are all found.
find_ranks() {
    local role=$1 leader=${run_pids[$1]:-} list task line child entry rank found
    [ -n "$leader" ] || return 0
    local pairs=()
    read -r -a pairs <<<"${run_rank_pids[$role]:-}"
    list=" ${run_rank_pids[$role]:-} " found=${#pairs[@]}
    [ "$found" -lt "${run_rank_count[$role]}" ] || return 0
    for task in /proc/"$leader"/task/*/children; do
        line=""
        { read -r line <"$task"; } 2>/dev/null || true
        for child in $line; do
            [[ "$list" != *" $child:"* ]] || continue
            rank=""
            local environment=()
            { mapfile -d '' -t environment <"/proc/$child/environ"; } 2>/dev/null || continue
            for entry in "${environment[@]}"; do
                case $entry in OMPI_COMM_WORLD_RANK=* | PMIX_RANK=*) rank=${entry#*=} ;; esac
            done
            [ -n "$rank" ] || continue
            list+="$child:$rank "
            found=$((found + 1))
        done
    done
    list=${list# }
    run_rank_pids[$role]=${list% }
    if [ "$found" -ge "${run_rank_count[$role]}" ]; then
        local text="" pair
        for pair in ${run_rank_pids[$role]}; do text+="${pair#*:} ${pair%%:*}"$'\n'; done
        write_launcher_file "$run_dir/$role.ranks" "$text"
    fi
}

# One look at the ranks of every role on several, from the follow loop: finds new ranks, notes the first
# rank that ended while mpirun runs, and once mpirun has said which rank failed (or 3 s after, if it says
# nothing by then) stops that participant (mpirun and the other ranks) at once.
watch_ranks() {
    local role pair now
    for role in "${!run_rank_count[@]}"; do
        [ -n "${run_pids[$role]:-}" ] || continue
        find_ranks "$role"
        [ -z "$rank_death_role" ] || continue
        for pair in ${run_rank_pids[$role]:-}; do
            if ! alive "${pair%%:*}"; then
                rank_death_role=$role rank_death_pid=${pair%%:*} rank_death_rank=${pair#*:}
                clock_ms rank_death_ms
                break
            fi
        done
    done
    [ -n "$rank_death_role" ] && [ -z "$rank_fault" ] && [ -n "${run_pids[$rank_death_role]:-}" ] || return 0
    # All ranks end together at the end of a run (MPI_Finalize); a rank that ended alone has failed.
    clock_ms now
    if grep -qE 'mpirun noticed that process rank|exited with non-zero status' "$run_dir/$rank_death_role.log" 2>/dev/null ||
        [ $((now - rank_death_ms)) -gt 3000 ]; then
        rank_fault=$rank_death_role
        signal_role KILL "$rank_fault"
    fi
}

# Sets rank_text to how a rank of role $1 ended, from mpirun's message in its log (Open MPI 4.1: "mpirun
# noticed that process rank N with PID P on node H exited on signal S (NAME)", or, for an exit status, the
# process name [[job,1],N] and its "Exit code"), else from what the launcher saw; empty if neither says.
rank_end_text() {
    local log="$run_dir/$1.log" line rank code
    rank_text=""
    line=$(grep -m1 -oE 'process rank [0-9]+ with PID [0-9]+ on node [^ ]+ exited on signal [0-9]+( \([^)]*\))?' "$log" 2>/dev/null) || line=""
    if [ -n "$line" ]; then
        rank=${line#process rank }
        rank_text="its rank ${rank%% *} exited on signal ${line#*exited on signal }"
    elif grep -q 'exited with non-zero status' "$log" 2>/dev/null; then
        rank=$(grep -m1 -oE 'Process name: +\[\[[0-9]+,[0-9]+\],[0-9]+\]' "$log" | grep -oE '[0-9]+\]$') || rank=""
        code=$(grep -m1 -oE 'Exit code: +[0-9]+' "$log" | grep -oE '[0-9]+$') || code=""
        [ -z "$rank" ] || rank_text="its rank ${rank%]} exited with status ${code:-?}"
    fi
    if [ -n "$rank_text" ]; then
        rank_text+=" (mpirun's message in $log)"
    elif [ "$rank_death_role" = "$1" ]; then
        rank_text="its rank $rank_death_rank (pid $rank_death_pid) ended while the other ranks ran"
    fi
}
