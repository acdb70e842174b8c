// A first-in first-out queue in one contiguous buffer, for the short histories and reorder
// buffers the closed loop keeps every tick (the EKF's held measurements and yaw history, a
// controller's recent commands, the estimates in flight). Unlike std::deque, which allocates a
// block whenever its back crosses one and frees one whenever its front does, it allocates only
// while it grows past its largest size so far: a queue that stays about the same length
// allocates nothing in the steady state, and copy-assigning one to a queue with enough capacity
// allocates nothing either. Its iterators are random access (std::upper_bound works on it).
//
// pop_front() only moves the front; the popped slots are reclaimed in one move of the live
// elements once they are as many as the live ones (amortised O(1) per pop). Iterators and
// references stay valid until the next push_back, insert, pop_front or clear.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace carbench::core {

template <class T>
class SlidingQueue {
 public:
  using value_type = T;
  using iterator = typename std::vector<T>::iterator;
  using const_iterator = typename std::vector<T>::const_iterator;

  SlidingQueue() = default;
  SlidingQueue(const SlidingQueue& other) : items_(other.begin(), other.end()) {}
  SlidingQueue(SlidingQueue&& other) noexcept : items_(std::move(other.items_)), head_(std::exchange(other.head_, 0)) {
    other.items_.clear();
  }
  // Copies the live elements only, into the capacity this queue already has where it suffices.
  SlidingQueue& operator=(const SlidingQueue& other) {
    if (this != &other) {
      items_.assign(other.begin(), other.end());
      head_ = 0;
    }
    return *this;
  }
  SlidingQueue& operator=(SlidingQueue&& other) noexcept {
    if (this != &other) {
      items_ = std::move(other.items_);
      head_ = std::exchange(other.head_, 0);
      other.items_.clear();
    }
    return *this;
  }

  bool empty() const { return head_ == items_.size(); }
  std::size_t size() const { return items_.size() - head_; }

  iterator begin() { return items_.begin() + static_cast<std::ptrdiff_t>(head_); }
  iterator end() { return items_.end(); }
  const_iterator begin() const { return items_.begin() + static_cast<std::ptrdiff_t>(head_); }
  const_iterator end() const { return items_.end(); }
  auto rbegin() { return items_.rbegin(); }
  auto rend() { return std::make_reverse_iterator(begin()); }

  T& operator[](std::size_t i) { return items_[head_ + i]; }
  const T& operator[](std::size_t i) const { return items_[head_ + i]; }
  T& front() { return items_[head_]; }
  const T& front() const { return items_[head_]; }
  T& back() { return items_.back(); }
  const T& back() const { return items_.back(); }

  void push_back(T value) { items_.push_back(std::move(value)); }
  template <class... Args>
  T& emplace_back(Args&&... args) {
    return items_.emplace_back(std::forward<Args>(args)...);
  }
  // Inserts before `pos` (moving the elements after it back by one).
  iterator insert(const_iterator pos, T value) { return items_.insert(pos, std::move(value)); }
  void pop_front() {
    ++head_;
    if (head_ == items_.size()) {
      clear();
    } else if (2 * head_ >= items_.size()) {
      items_.erase(items_.begin(), items_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
  }
  // Keeps the capacity.
  void clear() {
    items_.clear();
    head_ = 0;
  }

 private:
  std::vector<T> items_;  // items_[head_ ..] are the queue, oldest first
  std::size_t head_ = 0;
};

}  // namespace carbench::core
