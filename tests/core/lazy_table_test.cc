#include "relume/lazy_table.h"

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace relume {
namespace {

TEST(LazyTable, ComputesAnEntryOnceWhenAlone) {
  LazyTable<int> table(3);
  int calls = 0;
  auto square = [&](int i) {
    return table.Get(size_t(i), [&] {
      ++calls;
      return i * i;
    });
  };
  EXPECT_EQ(square(2), 4);
  EXPECT_EQ(square(2), 4);
  EXPECT_EQ(square(1), 1);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(table.Size(), 3u);
}

// Many threads asking for the same entries at once all get the right values, and once they
// are done every entry is published: asking again computes nothing.
TEST(LazyTable, ThreadsShareEntriesWithoutLosingValues) {
  constexpr size_t kEntries = 4096;
  LazyTable<uint64_t> table(kEntries);
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  threads.reserve(4);
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&] {
      for (size_t i = 0; i < kEntries; ++i) {
        if (table.Get(i, [&] { return uint64_t(i) * 7919u; }) != uint64_t(i) * 7919u) ++wrong;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(wrong.load(), 0);
  int recomputed = 0;
  for (size_t i = 0; i < kEntries; ++i) {
    EXPECT_EQ(table.Get(i, [&] { return ++recomputed, uint64_t(0); }), uint64_t(i) * 7919u);
  }
  EXPECT_EQ(recomputed, 0);
}

}  // namespace
}  // namespace relume
