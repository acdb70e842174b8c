#include "batch/worker_pool.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace carbench::batch {

int workerCount(int requested, std::size_t items) {
  int n = requested > 0 ? requested : static_cast<int>(std::thread::hardware_concurrency());
  n = std::max(n, 1);
  if (items > 0 && static_cast<std::size_t>(n) > items) n = static_cast<int>(items);
  return n;
}

void parallelFor(std::size_t count, int jobs, const std::function<void(std::size_t)>& fn,
                 const std::function<void()>& tick, std::chrono::milliseconds tick_interval) {
  if (count == 0) {
    if (tick) tick();
    return;
  }
  const int n = workerCount(jobs, count);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable cv;
  int finished = 0;
  std::exception_ptr error;

  auto worker = [&] {
    while (!stop.load()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) break;
      try {
        fn(i);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
    std::lock_guard lock(mutex);
    ++finished;
    cv.notify_all();
  };

  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(n));
  try {
    for (int t = 0; t < n; ++t) threads.emplace_back(worker);
  } catch (...) {  // could not start a thread: let the started ones stop, then report
    stop = true;
    for (auto& t : threads) t.join();
    throw;
  }
  const int started = static_cast<int>(threads.size());
  {
    std::unique_lock lock(mutex);
    while (finished < started) {
      cv.wait_for(lock, tick_interval);
      if (tick && finished < started) {
        lock.unlock();
        tick();
        lock.lock();
      }
    }
  }
  for (auto& t : threads) t.join();
  if (tick) tick();
  if (error) std::rethrow_exception(error);
}

}  // namespace carbench::batch
