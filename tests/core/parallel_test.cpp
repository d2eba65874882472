#include "posecast/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace posecast {
namespace {

using Chunks = std::set<std::pair<size_t, size_t>>;

// the chunks one call hands to fn, whichever threads ran them
Chunks ChunksOf(size_t n, int threads, size_t min_chunk) {
  std::mutex m;
  Chunks chunks;
  ParallelFor(
      n,
      [&](size_t b, size_t e) {
        std::lock_guard<std::mutex> lock(m);
        chunks.insert({b, e});
      },
      threads, min_chunk);
  return chunks;
}

TEST(ParallelForTest, ChunkBoundariesAreFixed) {
  // chunk c of k covers [n c / k, n (c + 1) / k) with k = min(threads, ceil(n / min_chunk))
  EXPECT_EQ(ChunksOf(10, 3, 1), (Chunks{{0, 3}, {3, 6}, {6, 10}}));
  EXPECT_EQ(ChunksOf(10, 8, 4), (Chunks{{0, 3}, {3, 6}, {6, 10}}));
  EXPECT_EQ(ChunksOf(7, 2, 1), (Chunks{{0, 3}, {3, 7}}));
  EXPECT_EQ(ChunksOf(5, 1, 1), (Chunks{{0, 5}}));
  EXPECT_EQ(ChunksOf(5, 4, 10), (Chunks{{0, 5}}));
  EXPECT_TRUE(ChunksOf(0, 4, 1).empty());
  // more chunks than the pool has threads: the same boundaries
  EXPECT_EQ(ChunksOf(16, 8, 1).size(), 8u);
  EXPECT_EQ(*ChunksOf(16, 8, 1).rbegin(), (std::pair<size_t, size_t>{14, 16}));
}

TEST(ParallelForTest, RunsChunksOnAnotherThread) {
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> elsewhere{0}, arrived{0}, waited_out{0};
  // each chunk waits (at most 10 s) until both have started: they must run at once
  ParallelFor(
      2,
      [&](size_t, size_t) {
        ++arrived;
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (arrived < 2 && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
        if (arrived < 2) ++waited_out;
        if (std::this_thread::get_id() != caller) ++elsewhere;
      },
      2, 1);
  EXPECT_EQ(waited_out.load(), 0);
  EXPECT_EQ(elsewhere.load(), 1);
}

TEST(ParallelForTest, NestedCallsRunInlineWithTheSameChunks) {
  std::mutex m;
  std::vector<Chunks> inner(4);
  std::vector<std::thread::id> outer_thread(4), inner_thread(4);
  ParallelFor(
      4,
      [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
          ParallelFor(
              9,
              [&](size_t ib, size_t ie) {
                std::lock_guard<std::mutex> lock(m);
                inner[i].insert({ib, ie});
                inner_thread[i] = std::this_thread::get_id();
              },
              3, 1);
          std::lock_guard<std::mutex> lock(m);
          outer_thread[i] = std::this_thread::get_id();
        }
      },
      4, 1);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(inner[i], (Chunks{{0, 3}, {3, 6}, {6, 9}})) << i;
    EXPECT_EQ(inner_thread[i], outer_thread[i]) << i;
  }
}

TEST(ParallelForTest, ConcurrentCallersGetTheirOwnResults) {
  constexpr int kCalls = 300;
  auto caller = [](int id, std::vector<long>* sums) {
    for (int call = 0; call < kCalls; ++call) {
      const size_t n = 50 + static_cast<size_t>(call % 7) * 13;
      std::vector<long> v(n, 0);
      ParallelFor(
          n,
          [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) v[i] += static_cast<long>(i) * id;
          },
          2 + call % 3, 4);
      long sum = 0;
      for (long x : v) sum += x;
      sums->push_back(sum);
    }
  };
  std::vector<long> a, b;
  std::thread ta(caller, 1, &a), tb(caller, 2, &b);
  ta.join();
  tb.join();
  ASSERT_EQ(a.size(), static_cast<size_t>(kCalls));
  ASSERT_EQ(b.size(), static_cast<size_t>(kCalls));
  for (int call = 0; call < kCalls; ++call) {
    const long n = 50 + (call % 7) * 13;
    const long expected = n * (n - 1) / 2;
    EXPECT_EQ(a[call], expected) << call;
    EXPECT_EQ(b[call], 2 * expected) << call;
  }
}

TEST(ParallelForTest, RethrowsTheLowestChunksExceptionAfterAllChunksRan) {
  std::atomic<int> ran{0};
  try {
    ParallelFor(
        4,
        [&](size_t b, size_t) {
          ++ran;
          if (b >= 2) throw std::runtime_error("chunk " + std::to_string(b));
        },
        4, 1);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "chunk 2");
  }
  EXPECT_EQ(ran.load(), 4);
  // the pool still works afterwards
  std::atomic<size_t> covered{0};
  ParallelFor(
      100, [&](size_t b, size_t e) { covered += e - b; }, 2, 1);
  EXPECT_EQ(covered.load(), 100u);
}

TEST(ParallelForTest, NestedExceptionsReachTheOuterCaller) {
  EXPECT_THROW(ParallelFor(
                   2,
                   [](size_t, size_t) {
                     ParallelFor(
                         2,
                         [](size_t b, size_t) {
                           if (b == 1) throw std::logic_error("inner");
                         },
                         2, 1);
                   },
                   2, 1),
               std::logic_error);
}

TEST(ParallelForTest, ManySmallCalls) {
  std::vector<int> hits(64, 0);
  for (int call = 0; call < 20000; ++call) {
    ParallelFor(
        hits.size(),
        [&](size_t b, size_t e) {
          for (size_t i = b; i < e; ++i) ++hits[i];
        },
        2, 1);
  }
  for (int h : hits) EXPECT_EQ(h, 20000);
}

}  // namespace
}  // namespace posecast
