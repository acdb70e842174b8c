// A deterministic mutation engine for the fuzz driver: each call turns one input of the corpus
// into a new one with one to four stacked edits. Byte-level edits (flip, set, erase, duplicate,
// truncate, splice with another input) find framing bugs in binary formats; token-level edits
// (a number replaced by an extreme one, a string by a hostile name, deep nesting, a line
// duplicated or dropped) reach the checks behind a text parser. The sequence of inputs is a pure
// function of (seed, corpus).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/random.h"

namespace carbench::fuzz {

class Mutator {
 public:
  Mutator(std::uint64_t seed, const std::vector<std::string>& corpus);
  // A new input from a corpus entry chosen at random.
  std::string next();

 private:
  std::size_t below(std::size_t n);  // uniform in [0, n); 0 when n == 0
  void mutateOnce(std::string& s);
  void flipBit(std::string& s);
  void setByte(std::string& s);
  void eraseRange(std::string& s);
  void duplicateRange(std::string& s);
  void truncate(std::string& s);
  void splice(std::string& s);
  void replaceNumber(std::string& s);
  void replaceString(std::string& s);
  void nest(std::string& s);
  void editLine(std::string& s);

  core::RandomStream rng_;
  const std::vector<std::string>& corpus_;
};

}  // namespace carbench::fuzz
