// Test helper: the message of the core::ConfigError that `f` throws, or "(no error)".
#pragma once

#include <functional>
#include <string>

#include "core/error.h"

namespace carbench::test_support {

inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace carbench::test_support
