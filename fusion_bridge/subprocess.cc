// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/subprocess.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace mvs {

std::string SubprocessResult::OutputTail(int max_lines) const {
  size_t end = output.size();
  while (end > 0 && output[end - 1] == '\n') --end;
  size_t begin = end;
  int lines = 0;
  while (begin > 0) {
    if (output[begin - 1] == '\n' && ++lines >= max_lines) break;
    --begin;
  }
  return output.substr(begin, end - begin);
}

namespace {

struct FileActions {
  posix_spawn_file_actions_t actions;
  FileActions() { posix_spawn_file_actions_init(&actions); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions); }
};

}  // namespace

SubprocessResult RunSubprocess(const std::vector<std::string>& argv, const SubprocessOptions& options) {
  if (argv.empty() || argv[0].empty()) throw std::runtime_error("RunSubprocess: no program given");
  int pipe_fds[2];
  // Close-on-exec, so children spawned by other threads do not inherit (and hold open) this pipe.
  if (pipe2(pipe_fds, O_CLOEXEC) != 0)
    throw std::runtime_error("RunSubprocess: pipe2() failed: " + std::string(strerror(errno)));

  FileActions file_actions;
  posix_spawn_file_actions_addclose(&file_actions.actions, pipe_fds[0]);
  posix_spawn_file_actions_adddup2(&file_actions.actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&file_actions.actions, pipe_fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&file_actions.actions, pipe_fds[1]);
  posix_spawn_file_actions_addopen(&file_actions.actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);

  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);

  pid_t pid = 0;
  const auto start = std::chrono::steady_clock::now();
  const int spawn_error = posix_spawnp(&pid, argv[0].c_str(), &file_actions.actions, nullptr, args.data(), environ);
  close(pipe_fds[1]);
  if (spawn_error != 0) {
    close(pipe_fds[0]);
    throw std::runtime_error("cannot run '" + argv[0] + "': " + strerror(spawn_error) +
                             " (is it installed and on PATH? give its path explicitly otherwise)");
  }

  SubprocessResult result;
  char buffer[4096];
  while (true) {
    const ssize_t n = read(pipe_fds[0], buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    const std::string chunk(buffer, static_cast<size_t>(n));
    if (options.on_output) options.on_output(chunk);
    result.output += chunk;
    if (result.output.size() > options.max_output_bytes) {
      result.output.erase(0, result.output.size() - options.max_output_bytes);
      result.output_truncated = true;
    }
  }
  close(pipe_fds[0]);

  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid on '" + argv[0] + "' failed: " + strerror(errno));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
    result.exit_code = 128 + result.signal;
  }
  return result;
}

}  // namespace mvs
