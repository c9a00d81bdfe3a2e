// SPDX-License-Identifier: BSD-3-Clause
// Runs a program as a child process (posix_spawnp, PATH lookup) and captures its stdout and stderr together.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace mvs {

struct SubprocessResult {
  int exit_code = -1;  // the program's exit status, or 128 + signal when a signal ended it (as shells report)
  int signal = 0;      // the signal that ended it, 0 if it exited
  std::string output;  // stdout and stderr interleaved as written, at most max_output_bytes (the tail)
  bool output_truncated = false;
  double seconds = 0;  // wall time from the start to the exit

  bool Succeeded() const { return signal == 0 && exit_code == 0; }
  // The last `max_lines` lines of the output.
  std::string OutputTail(int max_lines = 30) const;
};

struct SubprocessOptions {
  size_t max_output_bytes = 1 << 20;
  // Called with each chunk of output as it arrives (e.g. to echo COLMAP's progress); may be empty.
  std::function<void(const std::string&)> on_output;
};

// argv[0] is the program: a path, or a name looked up on PATH. Throws std::runtime_error when the program
// cannot be started (not found, not executable), naming it.
SubprocessResult RunSubprocess(const std::vector<std::string>& argv, const SubprocessOptions& options = {});

}  // namespace mvs
