// carbench-fuzz: a deterministic mutation fuzzer for carbench's readers (fuzz/targets.h).
//
//   carbench-fuzz TARGET [--runs N] [--seconds S] [--seed K] [--crashes DIR]
//   carbench-fuzz TARGET --replay FILE_OR_FOLDER...
//
// Each run feeds the target one input mutated from its seeds (fuzz/mutator.h); the sequence is a
// pure function of (target, seed, seeds), so a finding reproduces with the same command. A target
// may reject an input with core::ConfigError; any other exception, a signal (SIGSEGV, SIGABRT,
// stack overflow ...), a sanitizer report, a run longer than --timeout or an allocation past the
// memory limit is a finding: the input is written to DIR/TARGET-<hash>.input and the exit code is 1.
#include <sys/resource.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "core/error.h"
#include "core/random.h"
#include "fuzz/mutator.h"
#include "fuzz/targets.h"

// Present only in a sanitizer build (weak: null otherwise).
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));
// Under ASan an allocation past 4 GiB is a report (a finding), not a silent success of overcommit.
extern "C" const char* __asan_default_options() { return "max_allocation_size_mb=4096:allocator_may_return_null=0"; }

namespace {

namespace fs = std::filesystem;
using carbench::fuzz::Target;

struct Options {
  std::string target;
  long long runs = 10000;
  double seconds = 0.0;
  std::uint64_t seed = 1;
  std::string crashes = "fuzz-crashes";
  std::vector<std::string> replay;
  std::vector<std::string> extra_seeds;
  unsigned timeout_s = 20;
  long long memory_mb = 4096;
};

// What the signal handlers need, set before each input (async-signal-safe to read).
const std::string* g_input = nullptr;
char g_crash_file[4096] = {0};

void saveCurrentInput() {
  if (g_input == nullptr || g_crash_file[0] == 0) return;
  const int fd = ::open(g_crash_file, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < g_input->size()) {
    const ssize_t n = ::write(fd, g_input->data() + done, g_input->size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  const char msg[] = "carbench-fuzz: FINDING: the input is saved (see the file named above)\n";
  [[maybe_unused]] const ssize_t w = ::write(2, msg, sizeof msg - 1);
}

void onFatalSignal(int sig) {
  saveCurrentInput();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void onTimeout(int) {
  const char msg[] = "carbench-fuzz: FINDING: one input ran past --timeout\n";
  [[maybe_unused]] const ssize_t w = ::write(2, msg, sizeof msg - 1);
  saveCurrentInput();
  ::_exit(1);
}

// Crashes write the input before the process dies: signal handlers on their own stack (a stack
// overflow leaves none), or the sanitizer's death callback in a sanitizer build.
void installCrashHandlers(const Options& o) {
  if (__sanitizer_set_death_callback != nullptr) {
    __sanitizer_set_death_callback(saveCurrentInput);
  } else {
    static std::vector<char> alt_stack(1 << 16);
    stack_t ss{};
    ss.ss_sp = alt_stack.data();
    ss.ss_size = alt_stack.size();
    sigaltstack(&ss, nullptr);
    for (int sig : {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL}) {
      struct sigaction sa {};
      sa.sa_handler = onFatalSignal;
      sa.sa_flags = SA_ONSTACK;
      sigaction(sig, &sa, nullptr);
    }
    const rlim_t bytes = static_cast<rlim_t>(o.memory_mb) << 20;
    rlimit limit{bytes, bytes};
    setrlimit(RLIMIT_AS, &limit);  // an unbounded allocation then throws bad_alloc: a finding
  }
  std::signal(SIGALRM, onTimeout);
}

std::string hexHash(const std::string& s) { return fmt::format("{:016x}", carbench::core::hashName(s)); }

// Files named by a glob ("dir/*.ext", "dir/*") under the source folder, sorted.
std::vector<std::string> globFiles(const std::string& pattern) {
  const fs::path p = fs::path(CARBENCH_SOURCE_DIR) / pattern;
  const fs::path dir = p.parent_path();
  const std::string name = p.filename().string();
  const std::string ext = name.substr(name.find('*') + 1);
  std::vector<std::string> out;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string f = e.path().filename().string();
      if (e.is_regular_file() && f.size() >= ext.size() && f.compare(f.size() - ext.size(), ext.size(), ext) == 0) {
        out.push_back(e.path().string());
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> loadSeeds(const Target& t, const Options& o, const std::string& work) {
  std::vector<std::string> files;
  for (const auto& g : t.seed_globs) {
    for (auto& f : globFiles(g)) files.push_back(std::move(f));
  }
  for (auto& f : carbench::fuzz::generatedSeeds(t, work)) files.push_back(std::move(f));
  for (const auto& f : o.extra_seeds) files.push_back(f);
  std::vector<std::string> seeds;
  for (const auto& f : files) seeds.push_back(t.seed != nullptr ? t.seed(f) : carbench::fuzz::readBytes(f));
  return seeds;
}

// Runs one input; returns the finding ("" when the input passed or was rejected as bad input).
std::string runOne(const Target& t, const std::string& input, const std::string& work, const Options& o,
                   bool* rejected) {
  g_input = &input;
  ::alarm(o.timeout_s);
  std::string finding;
  *rejected = false;
  try {
    t.run(input, work);
  } catch (const carbench::core::ConfigError&) {
    *rejected = true;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    finding = fmt::format("an exception other than ConfigError escaped: {}{}", what.substr(0, 400),
                          what.size() > 400 ? " ..." : "");
  } catch (...) {
    finding = "an exception other than ConfigError escaped (not a std::exception)";
  }
  ::alarm(0);
  g_input = nullptr;
  return finding;
}

int reportFinding(const Options& o, const std::string& input, const std::string& finding) {
  const std::string file = fmt::format("{}/{}-{}.input", o.crashes, o.target, hexHash(input));
  std::ofstream(file, std::ios::binary).write(input.data(), static_cast<std::streamsize>(input.size()));
  std::fprintf(stderr, "carbench-fuzz: FINDING in %s: %s\n  input: %s\n  reproduce: carbench-fuzz %s --replay %s\n",
               o.target.c_str(), finding.c_str(), file.c_str(), o.target.c_str(), file.c_str());
  return 1;
}

std::vector<std::string> replayFiles(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  for (const auto& a : args) {
    if (fs::is_directory(a)) {
      for (const auto& e : fs::directory_iterator(a)) {
        if (e.is_regular_file()) files.push_back(e.path().string());
      }
    } else {
      files.push_back(a);
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

int replay(const Target& t, const Options& o, const std::string& work) {
  int rejected_count = 0;
  const auto files = replayFiles(o.replay);
  for (const auto& f : files) {
    if (!fs::is_regular_file(f)) throw carbench::core::ConfigError(fmt::format("--replay {}: no such file", f));
    const std::string input = t.seed != nullptr && f.ends_with(".yaml") ? t.seed(f) : carbench::fuzz::readBytes(f);
    bool rejected = false;
    const std::string finding = runOne(t, input, work, o, &rejected);
    if (!finding.empty()) return reportFinding(o, input, finding);
    rejected_count += rejected;
  }
  std::printf("carbench-fuzz %s: %zu inputs replayed, no finding (%d rejected as bad input)\n", o.target.c_str(),
              files.size(), rejected_count);
  std::fflush(stdout);
  return 0;
}

int fuzz(const Target& t, const Options& o, const std::string& work) {
  const auto seeds = loadSeeds(t, o, work);
  if (seeds.empty()) throw carbench::core::ConfigError(fmt::format("target {}: no seed files found", o.target));
  carbench::fuzz::Mutator mutator(o.seed, seeds);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&start] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  long long runs = 0, rejected_count = 0;
  double next_report = 10.0;
  // The seeds themselves first (a seed that fails is a finding too), then mutations.
  for (std::size_t i = 0; (o.runs == 0 || runs < o.runs) && (o.seconds <= 0 || elapsed() < o.seconds); ++i, ++runs) {
    const std::string input = i < seeds.size() ? seeds[i] : mutator.next();
    bool rejected = false;
    const std::string finding = runOne(t, input, work, o, &rejected);
    if (!finding.empty()) return reportFinding(o, input, finding);
    rejected_count += rejected;
    if (elapsed() >= next_report) {
      std::printf("carbench-fuzz %s: %lld runs in %.0f s, %lld rejected as bad input\n", o.target.c_str(), runs + 1,
                  elapsed(), rejected_count);
      std::fflush(stdout);
      next_report += 10.0;
    }
  }
  std::printf("carbench-fuzz %s: %lld runs (%zu seeds, seed %llu) in %.1f s, no finding; %lld rejected as bad input\n",
              o.target.c_str(), runs, seeds.size(), static_cast<unsigned long long>(o.seed), elapsed(), rejected_count);
  std::fflush(stdout);  // a sanitizer's exit-time report ends the process without flushing
  return 0;
}

std::string targetList() {
  std::string s = "Targets:\n";
  for (const auto& t : carbench::fuzz::targets()) s += fmt::format("  {:<8} {}\n", t.name, t.doc);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"carbench-fuzz: deterministic mutation fuzzing of carbench's readers. An input a reader rejects\n"
               "with a ConfigError (exit 2 in carbench) passes; anything else is a finding, saved to --crashes."};
  Options o;
  app.add_option("target", o.target, "what to fuzz (see the list below)")->required();
  app.add_option("--runs", o.runs, "inputs to run, seeds included (0: no limit; stop with --seconds)")->check(CLI::NonNegativeNumber);
  app.add_option("--seconds", o.seconds, "stop after this many seconds of wall time (0: no limit)")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", o.seed, "seed of the mutation sequence: same seed, same inputs");
  app.add_option("--crashes", o.crashes, "folder for the inputs of findings (created)");
  app.add_option("--corpus", o.extra_seeds, "extra seed files, after the target's own")->check(CLI::ExistingFile);
  app.add_option("--replay", o.replay, "run these inputs (files or folders) once each, unmutated")->check(CLI::ExistingPath);
  app.add_option("--timeout", o.timeout_s, "seconds one input may run before it is a finding")->check(CLI::Range(1u, 3600u));
  app.add_option("--memory-mb", o.memory_mb, "address-space limit of a plain build (MiB; sanitizer builds cap allocations at 4096)")
      ->check(CLI::Range(256LL, 1LL << 20));
  app.footer(targetList() +
             "\nExamples:\n"
             "  carbench-fuzz config --runs 2000                 the short run ctest does\n"
             "  carbench-fuzz carmen --seconds 600 --seed 7      ten minutes, another sequence\n"
             "  carbench-fuzz g2o --replay fuzz/regressions/g2o  the inputs of past findings");
  CLI11_PARSE(app, argc, argv);
  const Target* t = carbench::fuzz::findTarget(o.target);
  if (t == nullptr) {
    std::fprintf(stderr, "carbench-fuzz: unknown target '%s'\n%s", o.target.c_str(), targetList().c_str());
    return 2;
  }
  char work_template[] = "/tmp/carbench-fuzz-XXXXXX";
  const char* work = ::mkdtemp(work_template);
  if (work == nullptr) {
    std::perror("carbench-fuzz: cannot create a scratch folder in /tmp");
    return 2;
  }
  int code = 2;
  try {
    fs::create_directories(o.crashes);
    std::snprintf(g_crash_file, sizeof g_crash_file, "%s/%s-crash.input", o.crashes.c_str(), o.target.c_str());
    installCrashHandlers(o);
    code = o.replay.empty() ? fuzz(*t, o, work) : replay(*t, o, work);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carbench-fuzz: error: %s\n", e.what());
  }
  std::error_code ec;
  fs::remove_all(work, ec);
  return code;
}
