// Fuzz targets: each feeds one input to a reader exactly as the command that reads such a file
// does. An input the reader rejects with core::ConfigError is a pass (that is the contract: bad
// input becomes exit 2); any other exception, a crash or a sanitizer report is a finding.
#pragma once

#include <string>
#include <vector>

namespace carbench::fuzz {

struct Target {
  const char* name;
  const char* doc;
  // Seeds: files under the source folder (glob patterns relative to it).
  std::vector<std::string> seed_globs;
  // Runs one input. `work` is an empty-at-start scratch folder the target may write into.
  void (*run)(const std::string& input, const std::string& work);
  // Turns a seed file into an input (most targets: the file's bytes); empty: use the bytes.
  std::string (*seed)(const std::string& file) = nullptr;
};

const std::vector<Target>& targets();
// The bytes of a file (empty when it cannot be read).
std::string readBytes(const std::string& file);
const Target* findTarget(const std::string& name);

// Seeds built in code rather than shipped (the bag target writes a small bag of every message
// type carbench decodes), written into `work`; returns the files.
std::vector<std::string> generatedSeeds(const Target& target, const std::string& work);

}  // namespace carbench::fuzz
