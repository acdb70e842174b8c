// A fixed number of worker threads taking items from a shared counter; the calling thread
// waits and runs a periodic `tick` (progress output) meanwhile.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>

namespace carbench::batch {

// Worker threads for `requested` jobs (0: one per hardware thread), at least 1, at most `items`.
int workerCount(int requested, std::size_t items);

// Calls fn(i) for every i in [0, count) on `jobs` threads (each i exactly once, in increasing
// order of start). If fn throws, no new items start, the running ones finish and the first
// exception is rethrown here. `tick` runs on the calling thread about every `tick_interval`
// and once at the end.
void parallelFor(std::size_t count, int jobs, const std::function<void(std::size_t)>& fn,
                 const std::function<void()>& tick = {},
                 std::chrono::milliseconds tick_interval = std::chrono::milliseconds(250));

}  // namespace carbench::batch
