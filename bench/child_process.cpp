#include "bench/child_process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "common/base/error.h"

extern char** environ;

namespace ca {
namespace {

// posix_spawn's file actions, released on every path out.
class FileActions {
 public:
  FileActions() { posix_spawn_file_actions_init(&actions_); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
  posix_spawn_file_actions_t* get() { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

double seconds(const timeval& t) {
  return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
}

}  // namespace

ChildRun run_child(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  CA_CHECK(!argv.empty());
  FileActions actions;
  const int flags = O_WRONLY | O_CREAT | O_APPEND;
  if (posix_spawn_file_actions_addopen(actions.get(), 1, log.c_str(), flags, 0644) != 0 ||
      posix_spawn_file_actions_adddup2(actions.get(), 1, 2) != 0)
    throw InputError("cannot prepare the log " + log.string());
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  if (const int e =
          posix_spawn(&pid, argv[0].c_str(), actions.get(), nullptr, args.data(), environ);
      e != 0)
    throw InputError("cannot start " + argv[0] + ": " + std::strerror(e));
  int status = 0;
  rusage usage{};
  pid_t reaped = 0;
  do {
    reaped = wait4(pid, &status, 0, &usage);
  } while (reaped < 0 && errno == EINTR);
  CA_CHECK_EQ(reaped, pid);

  ChildRun run;
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.cpu_seconds = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  run.peak_rss_bytes = static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;  // Linux: kB
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return run;
}

}  // namespace ca
