#pragma once
// Running another program without a shell: the arguments go to it as a vector, so no path or
// value (an output directory with quotes, a name read from a checkpoint) is ever parsed by a
// shell. The program is looked up on PATH unless it contains a '/'.
#include <spawn.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace rheodem::io {

struct ProcessResult {
  bool started = false;  // false: the program could not be run (not found, not executable), or it
                         // exited with 127, which is how a failed exec reports itself
  int exit_code = -1;    // its exit status; 128 + N when signal N ended it
};

namespace detail {
inline ProcessResult wait_for(pid_t pid) {
  ProcessResult r;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return r;
  // posix_spawnp reports a failed exec as exit status 127 from the child
  r.started = !(WIFEXITED(status) && WEXITSTATUS(status) == 127);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// Starts argv[0] with the file actions; 0 if it could not be started.
inline pid_t spawn(const std::vector<std::string>& argv, const posix_spawn_file_actions_t* actions) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  return posix_spawnp(&pid, args[0], actions, nullptr, args.data(), environ) == 0 ? pid : 0;
}
}  // namespace detail

// Runs argv[0] with argv, waits for it; its stdout and stderr are ours. With quiet, its stderr
// goes to /dev/null (for a probe whose failure is expected and handled). A non-empty cwd is the
// program's working directory (a program that reads and writes files named relative to it).
inline ProcessResult run_program(const std::vector<std::string>& argv, bool quiet = false,
                                 const std::filesystem::path& cwd = {}) {
  if (argv.empty()) return {};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if ((quiet && posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0) != 0) ||
      (!cwd.empty() && posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str()) != 0)) {
    posix_spawn_file_actions_destroy(&actions);
    return {};
  }
  const pid_t pid = detail::spawn(argv, &actions);
  posix_spawn_file_actions_destroy(&actions);
  return pid ? detail::wait_for(pid) : ProcessResult{};
}

struct CapturedRun {
  ProcessResult result;
  std::string err;  // what the program wrote on its stderr
};

// As run_program, with the program's stderr read into `err` instead of reaching ours (its stdout
// is ours): for a caller that reports why a program failed in the program's own words.
inline CapturedRun run_program_capturing_stderr(const std::vector<std::string>& argv) {
  CapturedRun c;
  int fds[2];
  if (argv.empty() || pipe2(fds, O_CLOEXEC) != 0) return c;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  pid_t pid = 0;
  if (posix_spawn_file_actions_adddup2(&actions, fds[1], 2) == 0) pid = detail::spawn(argv, &actions);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  char buf[4096];
  while (pid) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0)
      c.err.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR)
      break;
  }
  ::close(fds[0]);
  if (pid) c.result = detail::wait_for(pid);
  return c;
}

}  // namespace rheodem::io
