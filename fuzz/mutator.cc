#include "fuzz/mutator.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>

namespace carbench::fuzz {
namespace {

// Numbers at the edges: overflow, underflow, not-a-number, integers past 32 and 64 bits, zero,
// negative, and plain ones that change a count.
constexpr std::array<std::string_view, 22> kNumbers = {
    "1e400", "-1e400", "1e-400", "nan", "inf", "-inf", "-0", "0", "-1", "1", "2", "255", "65536",
    "4294967296", "-2147483649", "9223372036854775807", "9223372036854775808", "99999999999999999999",
    "1e9", "3.4e38", "0.0000001", "1.5"};

// Strings that become names, paths and enumeration values.
constexpr std::array<std::string_view, 12> kStrings = {
    "", ".", "..", "../../escape", "/tmp/carbench_fuzz_abs", "a/b", "nan", "1e400", "\\u0000",
    "\\ud800", "flat", "ekf"};

// Bytes that end or open structure in the text formats read here.
constexpr std::array<char, 14> kBytes = {'\0', '\n', ' ', '[', ']', '{', '}', '"', ',', ':', '-', '.', '9', '\xff'};

bool isNumberChar(char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == '-' || c == '+'; }

}  // namespace

Mutator::Mutator(std::uint64_t seed, const std::vector<std::string>& corpus) : rng_(seed, "fuzz"), corpus_(corpus) {}

std::size_t Mutator::below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_.nextU64() % n); }

std::string Mutator::next() {
  std::string s = corpus_.empty() ? std::string() : corpus_[below(corpus_.size())];
  const std::size_t edits = 1 + below(4);
  for (std::size_t i = 0; i < edits; ++i) mutateOnce(s);
  return s;
}

void Mutator::mutateOnce(std::string& s) {
  switch (below(11)) {
    case 0: flipBit(s); break;
    case 1: setByte(s); break;
    case 2: eraseRange(s); break;
    case 3: duplicateRange(s); break;
    case 4: truncate(s); break;
    case 5: splice(s); break;
    case 6: nest(s); break;
    case 7: editLine(s); break;
    case 8: replaceString(s); break;
    default: replaceNumber(s); break;  // the edit that reaches range checks: twice as likely
  }
}

void Mutator::flipBit(std::string& s) {
  if (s.empty()) return;
  s[below(s.size())] ^= static_cast<char>(1u << below(8));
}

void Mutator::setByte(std::string& s) {
  if (s.empty()) return;
  const char c = rng_.bernoulli(0.5) ? kBytes[below(kBytes.size())] : static_cast<char>(below(256));
  s[below(s.size())] = c;
}

void Mutator::eraseRange(std::string& s) {
  if (s.empty()) return;
  const std::size_t at = below(s.size());
  s.erase(at, 1 + below(std::min<std::size_t>(64, s.size() - at)));
}

void Mutator::duplicateRange(std::string& s) {
  if (s.empty() || s.size() > (1u << 20)) return;
  const std::size_t at = below(s.size());
  const std::string piece = s.substr(at, 1 + below(64));
  s.insert(below(s.size() + 1), piece);
}

void Mutator::truncate(std::string& s) { s.resize(below(s.size() + 1)); }

void Mutator::splice(std::string& s) {
  if (corpus_.empty()) return;
  const std::string& other = corpus_[below(corpus_.size())];
  s = s.substr(0, below(s.size() + 1)) + other.substr(below(other.size() + 1));
}

void Mutator::replaceNumber(std::string& s) {
  // Start from a random position and take the next run of digits (with its sign and exponent).
  std::size_t at = s.find_first_of("0123456789", below(s.size() + 1));
  if (at == std::string::npos) at = s.find_first_of("0123456789");
  if (at == std::string::npos) return;
  std::size_t begin = at, end = at;
  while (begin > 0 && isNumberChar(s[begin - 1])) --begin;
  while (end < s.size() && isNumberChar(s[end])) ++end;
  s.replace(begin, end - begin, kNumbers[below(kNumbers.size())]);
}

void Mutator::replaceString(std::string& s) {
  std::size_t open = s.find('"', below(s.size() + 1));
  if (open == std::string::npos) open = s.find('"');
  if (open == std::string::npos) return;
  const std::size_t close = s.find('"', open + 1);
  if (close == std::string::npos) return;
  std::string value(kStrings[below(kStrings.size())]);
  if (rng_.bernoulli(0.1)) value.assign(300, 'a');  // past a file name's 255 bytes
  s.replace(open + 1, close - open - 1, value);
}

void Mutator::nest(std::string& s) {
  const std::size_t depth = rng_.bernoulli(0.05) ? 100000 : 1 + below(100);
  const bool object = rng_.bernoulli(0.5);
  const std::size_t at = below(s.size() + 1);
  std::string open, close;
  for (std::size_t i = 0; i < depth; ++i) {
    open += object ? "{\"a\":" : "[";
    close += object ? "}" : "]";
  }
  s.insert(at, open + "1" + close);
}

void Mutator::editLine(std::string& s) {
  // A whole line dropped, doubled or swapped with the next: what a truncated or concatenated log looks like.
  const std::size_t start = s.rfind('\n', below(s.size() + 1));
  const std::size_t begin = start == std::string::npos ? 0 : start + 1;
  std::size_t end = s.find('\n', begin);
  end = end == std::string::npos ? s.size() : end + 1;
  const std::string line = s.substr(begin, end - begin);
  switch (below(3)) {
    case 0: s.erase(begin, end - begin); break;
    case 1: s.insert(begin, line); break;
    default: {
      std::size_t next_end = s.find('\n', end);
      next_end = next_end == std::string::npos ? s.size() : next_end + 1;
      const std::string next = s.substr(end, next_end - end);
      s.replace(begin, next_end - begin, next + line);
    }
  }
}

}  // namespace carbench::fuzz
