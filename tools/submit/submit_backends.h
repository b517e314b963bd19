// Where the tasks of a round run: one Slurm job array plus a merge job that waits for it, or GNU
// parallel on this machine or over ssh. Both run the round's task script, DIR/round-K.task.sh
// INDEX (or with SLURM_ARRAY_TASK_ID), a few lines of sh that read the range and replace
// themselves by render (exec). Why a script and not darkroom-submit itself: render is then the
// task's only process start (render, like darkroom-submit, loads ~260 shared libraries: about
// 0.4 s of CPU each time here), and a signal sent to the task reaches render itself: Slurm's
// warning signal (--signal=B:TERM@60, to the batch shell, which is render) makes it write the whole
// samples it has before the time limit's SIGKILL.
#pragma once

#include <string>
#include <vector>

#include "tools/submit/submit_plan.h"

namespace darkroom::submit {

// Runs argv (looked up in PATH) and waits; returns its exit status (128 + signal when killed).
// When `captured` is set it receives the program's stdout. UserError when it cannot start.
int run_program(const std::vector<std::string>& argv, std::string* captured = nullptr);

// Writes DIR/round-K.task.sh for the plan (mode 0755) and returns its path. Before exec'ing
// render it leaves PART.running ("host pid": exec keeps the pid) for running_tasks().
std::string write_task_script(const std::string& dir, int round, const Plan& plan);

struct SlurmSubmission {
  std::string array_job, merge_job;
};

// Writes DIR/round-K.merge.sh, then submits it and task_script with sbatch: the array
// (one task per range of the round, logs in DIR/logs/) and the merge with
// --dependency=afterany on it. sbatch_args go to both jobs, after ours (so they can override).
// With dry_run, prints the sbatch command lines instead. Records the jobs in DIR/slurm-jobs.
SlurmSubmission submit_slurm(const std::string& self, const std::string& task_script,
                             const std::string& dir, int round, std::size_t tasks,
                             const std::vector<std::string>& sbatch_args, bool dry_run);

// Runs the round's tasks through GNU parallel (--joblog DIR/round-K.joblog, --retries 2 unless
// parallel_args say otherwise, --resume-failed so that running the same round again reruns only
// what failed) and waits; returns parallel's exit status (the number of failed tasks, capped).
int run_parallel(const std::string& task_script, const std::string& dir, int round,
                 std::size_t tasks, const std::vector<std::string>& parallel_args, bool dry_run);

// What is still queued or running for the plan in dir, one line each ("slurm job 12_3 RUNNING:
// samples 0-128", "pid 4711 on this host: part_0000-0128.exr"), with the ranges concerned.
struct RunningTask {
  std::string what;
  SampleRange range{};  // {0, 0} when unknown (a merge job)
};
std::vector<RunningTask> running_tasks(const std::string& dir);

std::string shell_quote(const std::string& word);

}  // namespace darkroom::submit
