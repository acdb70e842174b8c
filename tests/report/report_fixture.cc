#include "report/report_fixture.h"

#include <unistd.h>

#include <fstream>
#include <mutex>
#include <sstream>

#include "scenario/results.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::report::testing {

namespace fs = std::filesystem;

namespace {

// Removes this process's temp folders at exit.
struct TempRoot {
  fs::path root = fs::temp_directory_path() / ("carbench_report_test_" + std::to_string(::getpid()));
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

TempRoot& tempRoot() {
  static TempRoot t;
  return t;
}

}  // namespace

fs::path freshDir(const std::string& name) {
  const fs::path d = tempRoot().root / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const fs::path& runFolder() {
  static fs::path dir;
  static std::once_flag once;
  std::call_once(once, [] {
    dir = freshDir("run") / "standard_track";
    const auto sc = scenario::loadScenario(std::string(CARBENCH_TEST_DATA_DIR) + "/scenarios/standard_track.json",
                                           {R"(path.segments=[{"type":"line","length_m":1.0}])", "duration_s=6"});
    const auto result = scenario::runScenario(sc, sc.seed);
    scenario::writeRunFolder(dir.string(), sc, result);
  });
  return dir;
}

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {

// The position of the next "<tag" at or after `pos` that opens that tag (not a longer name).
std::size_t findOpenTag(const std::string& text, const std::string& tag, std::size_t pos) {
  const std::string open = "<" + tag;
  while ((pos = text.find(open, pos)) != std::string::npos) {
    const char next = pos + open.size() < text.size() ? text[pos + open.size()] : '\0';
    if (next == ' ' || next == '>' || next == '/') return pos;
    pos += open.size();
  }
  return std::string::npos;
}

}  // namespace

std::vector<std::string> elements(const std::string& text, const std::string& tag) {
  std::vector<std::string> out;
  const std::string close = "</" + tag + ">";
  std::size_t pos = 0;
  while ((pos = findOpenTag(text, tag, pos)) != std::string::npos) {
    const std::size_t end = text.find(close, pos);
    if (end == std::string::npos) break;
    out.push_back(text.substr(pos, end + close.size() - pos));
    pos = end + close.size();
  }
  return out;
}

std::vector<std::string> openTags(const std::string& text, const std::string& tag, const std::string& contains) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while ((pos = findOpenTag(text, tag, pos)) != std::string::npos) {
    const std::size_t end = text.find('>', pos);
    if (end == std::string::npos) break;
    std::string t = text.substr(pos, end + 1 - pos);
    if (contains.empty() || t.find(contains) != std::string::npos) out.push_back(std::move(t));
    pos = end + 1;
  }
  return out;
}

std::string attr(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t p = tag.find(key);
  if (p == std::string::npos) return "";
  const std::size_t b = p + key.size();
  return tag.substr(b, tag.find('"', b) - b);
}

double numAttr(const std::string& tag, const std::string& name) {
  const std::string v = attr(tag, name);
  return v.empty() ? std::nan("") : std::stod(v);
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

std::vector<std::pair<double, double>> polylinePoints(const std::string& tag) {
  std::vector<std::pair<double, double>> out;
  std::stringstream in(attr(tag, "points"));
  std::string pair;
  while (in >> pair) {
    const auto comma = pair.find(',');
    out.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
  }
  return out;
}

}  // namespace carbench::report::testing
