// Test helper: counts calls of the global operator new (and so of every standard container's
// allocation) while an AllocationCounter is alive, for tests that a steady-state tick allocates
// nothing. A test program that uses it links tests/support/allocation_counter.cc, which
// replaces the global allocation functions for the whole program. Eigen's dynamic matrices
// allocate with malloc and are not counted.
#pragma once

#include <cstdint>

namespace carbench::test_support {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  // operator new calls since construction (on this thread or another).
  std::int64_t count() const;

 private:
  std::int64_t start_;
};

}  // namespace carbench::test_support
