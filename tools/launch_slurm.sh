# shellcheck shell=bash
# ./capsim run CASE --slurm: a Slurm batch script of the run instead of the run (tools/launch.sh sources this
# file; docs/running.md, "The fluid on several ranks"). The job holds one task per fluid rank, each with the
# fluid's OpenMP threads; inside it the launcher runs the case as ever, its fluid under mpirun, which takes
# the job's tasks from Slurm. The checkout and its build must be on a file system the job's nodes share, as
# for a sweep's job array (tools/sweep.py, write_slurm).

# Writes RUNS/<case>.slurm for case file $1 (RUNS: CAPSIM_RUNS_DIR, else the checkout's runs/) and says where.
write_slurm_script() {
    local case_file=$1 bin="$build_dir/bin" runs=${CAPSIM_RUNS_DIR:-"$root/runs"} ranks threads name reason
    # The case's keys are checked here (a refusal is the coupler's, naming the key); the job runs the rest of
    # the checks, those of this host's memory included, where it runs.
    ranks=$("$bin/capsim-coupler" --value fluid.ranks "$case_file") || exit 1
    threads=$("$bin/capsim-coupler" --value numerics.fluid_threads "$case_file") || exit 1
    name=$("$bin/capsim-coupler" --run-folder-prefix "$case_file") || exit 1
    [ "$threads" -gt 0 ] || threads=1 # OpenMP's default would be every core of the node for each rank
    reason=$(mkdir -p "$runs" 2>&1) || die "cannot make the runs folder $runs (${reason##*: })"
    runs=$(cd "$runs" && pwd -P)
    local case_path
    case_path="$(cd "$(dirname -- "$case_file")" && pwd -P)/${case_file##*/}"
    local script="$runs/$name.slurm"
    local text
    text=$(
        cat <<EOF
#!/bin/bash
# Made by ./capsim run --slurm for $case_path: the run in one job, its fluid on $ranks MPI ranks of
# $threads OpenMP threads each (fluid.ranks, numerics.fluid_threads); the coupler and the membrane run beside
# the first rank. The run folder goes to $runs.
#   sbatch $script
#SBATCH --job-name=capsim-$name
#SBATCH --ntasks=$ranks
#SBATCH --cpus-per-task=$threads
#SBATCH --output=$runs/$name-slurm-%j.log
set -euo pipefail
export CAPSIM_RUNS_DIR=$(printf '%q' "$runs") CAPSIM_BUILD_DIR=$(printf '%q' "$build_dir") CAPSIM_NO_BUILD=1
# Each rank's threads, passed to the ranks by the launcher's mpirun (-x); mpirun starts the ranks on the
# job's tasks (CAPSIM_MPIRUN names another mpirun).
export OMP_NUM_THREADS=\${SLURM_CPUS_PER_TASK:-$threads}
exec $(printf '%q' "$root/capsim") run $(printf '%q' "$case_path")
EOF
    )
    reason=$({ printf '%s\n' "$text" >"$script.tmp" && chmod 755 "$script.tmp" && mv -f "$script.tmp" "$script"; } 2>&1) ||
        die "cannot write $script (${reason##*: })"
    say "wrote the Slurm batch script $script ($ranks fluid ranks of $threads threads each; submit it with sbatch $script); nothing was run"
}
