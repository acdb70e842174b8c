#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/sliding_queue.h"
#include "support/allocation_counter.h"

namespace carbench::core {
namespace {

std::vector<int> contents(const SlidingQueue<int>& q) { return {q.begin(), q.end()}; }

TEST(SlidingQueue, IsFirstInFirstOut) {
  SlidingQueue<int> q;
  EXPECT_TRUE(q.empty());
  for (int i = 0; i < 10; ++i) q.push_back(i);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(q.front(), i);
    q.pop_front();
  }
  q.push_back(10);
  EXPECT_EQ(contents(q), (std::vector<int>{7, 8, 9, 10}));
  EXPECT_EQ(q.size(), 4u);
  EXPECT_EQ(q[1], 8);
  EXPECT_EQ(q.back(), 10);
  EXPECT_EQ(std::vector<int>(q.rbegin(), q.rend()), (std::vector<int>{10, 9, 8, 7}));
  while (!q.empty()) q.pop_front();
  EXPECT_EQ(q.size(), 0u);
}

TEST(SlidingQueue, InsertsInOrderAfterPops) {
  SlidingQueue<int> q;
  for (int i : {1, 3, 5, 7}) q.push_back(i);
  q.pop_front();
  q.insert(std::upper_bound(q.begin(), q.end(), 4), 4);
  q.insert(q.begin(), 2);
  EXPECT_EQ(contents(q), (std::vector<int>{2, 3, 4, 5, 7}));
}

TEST(SlidingQueue, CopiesOnlyTheLiveElements) {
  SlidingQueue<int> a;
  for (int i = 0; i < 6; ++i) a.push_back(i);
  a.pop_front();
  a.pop_front();
  SlidingQueue<int> b(a);
  EXPECT_EQ(contents(b), (std::vector<int>{2, 3, 4, 5}));
  SlidingQueue<int> c;
  c.push_back(99);
  c = a;
  EXPECT_EQ(contents(c), (std::vector<int>{2, 3, 4, 5}));
  SlidingQueue<int> d(std::move(c));
  EXPECT_EQ(contents(d), (std::vector<int>{2, 3, 4, 5}));
  EXPECT_TRUE(c.empty());  // a moved-from queue is empty
}

// A queue of steady length, as the loop keeps them, allocates only while it first grows; so does
// copying it into a queue that held as much before. (A std::deque allocates a block every few
// dozen pushes for as long as it is used.)
TEST(SlidingQueue, SteadyLengthAllocatesNothing) {
  SlidingQueue<double> q, copy;
  for (int i = 0; i < 1000; ++i) {
    q.push_back(i);
    if (q.size() > 100) q.pop_front();
    copy = q;
  }
  const test_support::AllocationCounter allocations;
  for (int i = 0; i < 100000; ++i) {
    q.push_back(i);
    if (q.size() > 100) q.pop_front();
    copy = q;
  }
  EXPECT_EQ(allocations.count(), 0);
  EXPECT_EQ(copy.size(), 100u);
  EXPECT_EQ(copy.front(), 99900.0);
}

}  // namespace
}  // namespace carbench::core
