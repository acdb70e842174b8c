// Running another program (sbatch, a benchmark binary) without a shell: no quoting to get wrong,
// the arguments reach it as given.
#pragma once

#include <string>
#include <vector>

namespace carbench::core {

// Runs argv[0] (looked up on PATH when it has no '/') with argv, stdout and stderr inherited;
// returns its exit code, 128 + N when signal N ended it, 127 when it could not be started.
int runProgram(const std::vector<std::string>& argv);

struct ProgramOutput {
  int code = 127;   // as runProgram
  std::string out;  // everything it wrote to stdout
  std::string err;  // ... and to stderr (or why it could not be started)
};
// runProgram with stdout and stderr captured (both read as they come, so neither pipe fills up).
ProgramOutput runCaptured(const std::vector<std::string>& argv);

// `s` as one word for a POSIX shell: single-quoted, its own quotes written '\''. Words made only
// of letters, digits and -_./=:,+@% are returned as they are.
std::string shellQuote(const std::string& s);

}  // namespace carbench::core
