// The commands a controller sent recently, for predicting the motion they still cause: a
// command published at t_k acts from t_k + delay until the next one acts, so a prediction from
// `now` over the delay needs the commands published in [now - delay, now) and the last one
// before that (the one acting at the start). The path tracker's "history" prediction and the
// MPC's delay model both keep one.
#pragma once

#include <cstddef>

#include "control/limiter.h"
#include "core/sliding_queue.h"

namespace carbench::control {

class CommandHistory {
 public:
  struct Entry {
    double stamp;  // s, when the command was published
    VelocityCommand cmd;
  };

  // Appends the command published at `stamp` and drops the entries that no longer act in
  // [stamp, stamp + delay_s): all older than the horizon but the newest of them.
  void push(double stamp, const VelocityCommand& cmd, double delay_s) {
    entries_.push_back({stamp, cmd});
    while (entries_.size() > 1 && entries_[1].stamp + delay_s <= stamp) entries_.pop_front();
  }
  void clear() { entries_.clear(); }

  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }
  const Entry& operator[](std::size_t i) const { return entries_[i]; }
  // The newest entry (the history must not be empty); its command may be replaced by what the
  // limiter really sent.
  Entry& back() { return entries_.back(); }
  auto begin() const { return entries_.begin(); }
  auto end() const { return entries_.end(); }

 private:
  core::SlidingQueue<Entry> entries_;  // oldest first
};

}  // namespace carbench::control
