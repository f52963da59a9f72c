#pragma once
// Running another program without a shell: the arguments go to it as a vector, so no path or
// value (an output directory with quotes, a name read from a checkpoint) is ever parsed by a
// shell. The program is looked up on PATH unless it contains a '/'.
#include <filesystem>
#include <spawn.h>
#include <fcntl.h>
#include <sys/wait.h>

#include <cerrno>
#include <string>
#include <vector>

extern char** environ;

namespace rheodem::io {

struct ProcessResult {
  bool started = false;  // false: the program could not be run (not found, not executable), or it
                         // exited with 127, which is how a failed exec reports itself
  int exit_code = -1;    // its exit status; 128 + N when signal N ended it
};

// Runs argv[0] with argv, waits for it; its stdout and stderr are ours. With quiet, its stderr
// goes to /dev/null (for a probe whose failure is expected and handled). A non-empty cwd is the
// program's working directory (a program that reads and writes files named relative to it).
inline ProcessResult run_program(const std::vector<std::string>& argv, bool quiet = false,
                                 const std::filesystem::path& cwd = {}) {
  ProcessResult r;
  if (argv.empty()) return r;
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if ((quiet && posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0) != 0) ||
      (!cwd.empty() && posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str()) != 0)) {
    posix_spawn_file_actions_destroy(&actions);
    return r;
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return r;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return r;
  // posix_spawnp reports a failed exec as exit status 127 from the child
  r.started = !(WIFEXITED(status) && WEXITSTATUS(status) == 127);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

}  // namespace rheodem::io
