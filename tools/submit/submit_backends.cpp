// Running and submitting the tasks (submit_backends.h).
#include "tools/submit/submit_backends.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"

extern char** environ;

namespace darkroom::submit {
namespace fs = std::filesystem;

namespace {

std::vector<char*> c_argv(const std::vector<std::string>& argv) {
  std::vector<char*> pointers;
  for (const std::string& a : argv) pointers.push_back(const_cast<char*>(a.c_str()));
  pointers.push_back(nullptr);
  return pointers;
}

std::string joined(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    line += shell_quote(a);
  }
  return line;
}

std::string this_host() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

bool has_option(const std::vector<std::string>& args, const std::string& name) {
  for (const std::string& a : args)
    if (a == name || a.rfind(name + "=", 0) == 0) return true;
  return false;
}

}  // namespace

std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-+=/.,:@%") == std::string::npos)
    return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

int run_program(const std::vector<std::string>& argv, std::string* captured) {
  int pipe_fds[2] = {-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (captured) {
    if (::pipe(pipe_fds) != 0) fail("{}: cannot make a pipe: {}", argv[0], std::strerror(errno));
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
  }
  pid_t pid = 0;
  std::vector<char*> args = c_argv(argv);
  const int error = ::posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (captured) ::close(pipe_fds[1]);
  if (error != 0) {
    if (captured) ::close(pipe_fds[0]);
    fail("cannot run {}: {}", argv[0], std::strerror(error));
  }
  if (captured) {
    captured->clear();
    char buffer[4096];
    for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) != 0;) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      captured->append(buffer, std::size_t(n));
    }
    ::close(pipe_fds[0]);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
}

std::string write_task_script(const std::string& dir, int round, const Plan& plan) {
  const std::string ranges = round_file(dir, round);
  std::string render =
      fmt::format("{} {}", shell_quote(plan.render_program), shell_quote(plan.scene));
  for (const std::string& d : plan.defines) render += fmt::format(" -D {}", shell_quote(d));
  render +=
      fmt::format(" --spp $((end - begin)) --sample-offset \"$begin\" --seed {} -q", plan.seed);
  for (const std::string& a : plan.render_args) render += fmt::format(" {}", shell_quote(a));
  const int width = int(std::to_string(plan.total).size());  // as part_file_name pads
  const std::string text = fmt::format(
      "#!/bin/sh\n"
      "# darkroom-submit round {round}: task INDEX (argument 1, or Slurm's SLURM_ARRAY_TASK_ID)\n"
      "# renders line INDEX + 1 of {ranges}\n"
      "set -eu\n"
      "index=${{1:-${{SLURM_ARRAY_TASK_ID:?no task index: give one, or run as a Slurm array "
      "task}}}}\n"
      "range=$(sed -n \"$((index + 1))p\" {q_ranges})\n"
      "[ -n \"$range\" ] || {{ echo \"$0: no range $index in {ranges}\" >&2; exit 2; }}\n"
      "begin=${{range% *}} end=${{range#* }}\n"
      "part={q_dir}/part_$(printf '%0{w}d-%0{w}d' \"$begin\" \"$end\").exr\n"
      "echo \"$(uname -n) $$\" > \"$part.running\"  # exec keeps the pid: --status sees render\n"
      "exec {render} -o \"$part\"\n",
      fmt::arg("round", round), fmt::arg("ranges", ranges),
      fmt::arg("q_ranges", shell_quote(ranges)), fmt::arg("q_dir", shell_quote(dir)),
      fmt::arg("w", width), fmt::arg("render", render));
  const std::string path = (fs::path(dir) / fmt::format("round-{}.task.sh", round)).string();
  write_text_file(path, text, true);
  return path;
}

SlurmSubmission submit_slurm(const std::string& self, const std::string& task_script,
                             const std::string& dir, int round, std::size_t tasks,
                             const std::vector<std::string>& sbatch_args, bool dry_run) {
  const fs::path folder(dir);
  fs::create_directories(folder / "logs");
  const std::string merge_script = (folder / fmt::format("round-{}.merge.sh", round)).string();
  write_text_file(merge_script,
                  fmt::format("#!/bin/sh\n# darkroom-submit round {}: merges the valid parts once "
                              "the array is over (afterany)\nexec {} --merge {}\n",
                              round, shell_quote(self), shell_quote(dir)),
                  true);

  std::vector<std::string> array{
      "sbatch", "--parsable", "--job-name=darkroom-render", fmt::format("--array=0-{}", tasks - 1),
      "--chdir=" + dir,
      "--output=" + (folder / "logs" / fmt::format("round-{}-task-%a.log", round)).string(),
      // SIGTERM to render 60 s before the time limit: it writes what it has.
      "--signal=B:TERM@60"};
  array.insert(array.end(), sbatch_args.begin(), sbatch_args.end());
  array.push_back(task_script);
  std::vector<std::string> merge{
      "sbatch", "--parsable", "--job-name=darkroom-merge", "--chdir=" + dir,
      "--output=" + (folder / "logs" / fmt::format("round-{}-merge.log", round)).string()};
  merge.insert(merge.end(), sbatch_args.begin(), sbatch_args.end());

  SlurmSubmission jobs;
  if (dry_run) {
    merge.push_back("--dependency=afterany:<array job>");
    merge.push_back(merge_script);
    fmt::print("{}\n{}\n", joined(array), joined(merge));
    return jobs;
  }
  auto submit = [](const std::vector<std::string>& argv) {
    std::string out;
    const int status = run_program(argv, &out);
    // --parsable prints "jobid" or "jobid;cluster".
    std::string id = out.substr(0, out.find_first_of(";\n"));
    if (status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
      fail("sbatch failed (exit {}) for: {}", status, joined(argv));
    return id;
  };
  jobs.array_job = submit(array);
  merge.push_back("--dependency=afterany:" + jobs.array_job);
  merge.push_back(merge_script);
  jobs.merge_job = submit(merge);
  std::ofstream(folder / "slurm-jobs", std::ios::app)
      << round << ' ' << jobs.array_job << ' ' << jobs.merge_job << '\n';
  return jobs;
}

int run_parallel(const std::string& task_script, const std::string& dir, int round,
                 std::size_t tasks, const std::vector<std::string>& parallel_args, bool dry_run) {
  const fs::path folder(dir);
  std::vector<std::string> argv{
      "parallel",        "--joblog", (folder / fmt::format("round-{}.joblog", round)).string(),
      "--resume-failed", "--halt",   "never",
      "--line-buffer"};
  if (!has_option(parallel_args, "--retries")) argv.insert(argv.end(), {"--retries", "2"});
  argv.insert(argv.end(), parallel_args.begin(), parallel_args.end());
  // parallel hands the command to a shell (also over ssh): quoted once here.
  argv.push_back(shell_quote(task_script) + " {}");
  argv.push_back(":::");
  for (std::size_t i = 0; i < tasks; ++i) argv.push_back(std::to_string(i));
  if (dry_run) {
    fmt::print("{}\n", joined(argv));
    return 0;
  }
  return run_program(argv);
}

std::vector<RunningTask> running_tasks(const std::string& dir) {
  std::vector<RunningTask> running;
  const fs::path folder(dir);
  // Slurm: every job this plan submitted that squeue still knows.
  std::ifstream jobs(folder / "slurm-jobs");
  std::string line;
  while (std::getline(jobs, line)) {
    std::istringstream words(line);
    int round = 0;
    std::string array, merge;
    if (!(words >> round >> array >> merge)) continue;
    std::vector<SampleRange> ranges;
    try {
      ranges = read_round(dir, round);
    } catch (const UserError&) {
    }
    std::string out;
    int status = 0;
    try {
      status = run_program(
          {"squeue", "--noheader", "--array", "--jobs=" + array + "," + merge, "--format=%i|%K|%T"},
          &out);
    } catch (const UserError&) {
      running.push_back(
          {fmt::format("slurm jobs {} and {}: unknown (no squeue here)", array, merge)});
      continue;
    }
    if (status != 0) continue;  // squeue forgets finished jobs: "Invalid job id specified"
    std::istringstream rows(out);
    for (std::string row; std::getline(rows, row);) {
      const std::size_t a = row.find('|'), b = row.find('|', a + 1);
      if (a == std::string::npos || b == std::string::npos) continue;
      const std::string id = row.substr(0, a), index = row.substr(a + 1, b - a - 1),
                        state = row.substr(b + 1);
      RunningTask task{fmt::format("slurm job {} {}", id, state)};
      char* end = nullptr;
      const long i = std::strtol(index.c_str(), &end, 10);
      if (end != index.c_str() && *end == '\0' && i >= 0 && std::size_t(i) < ranges.size())
        task.range = ranges[std::size_t(i)];
      running.push_back(task);
    }
  }
  // This host: the markers of tasks whose process is alive and still renders that part.
  const std::string host = this_host();
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = ".running";
    if (name.size() <= suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string part = name.substr(0, name.size() - suffix.size());
    SampleRange range;
    if (!parse_part_file_name(part, range)) continue;
    std::string marker_host;
    long pid = 0;
    if (!(std::ifstream(entry.path()) >> marker_host >> pid) || marker_host != host || pid <= 0)
      continue;
    std::ifstream cmdline(fmt::format("/proc/{}/cmdline", pid), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(cmdline)),
                           std::istreambuf_iterator<char>());
    if (text.find(part) == std::string::npos) continue;  // gone, or the pid now belongs to another
    running.push_back({fmt::format("pid {} on this host: {}", pid, part), range});
  }
  return running;
}

}  // namespace darkroom::submit
