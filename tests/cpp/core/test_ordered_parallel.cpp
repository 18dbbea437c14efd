// gather_in_order: lists found by ranges in parallel come back joined in index order.
#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "skelform/core/ordered_parallel.h"

namespace skelform {
namespace {

// The multiples of 3 below n, each listed with its successor when it is even (a range appends a
// varying number of entries per index).
std::vector<std::size_t> serial(std::size_t n) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i)
    if (i % 3 == 0) {
      out.push_back(i);
      if (i % 2 == 0) out.push_back(i + 1);
    }
  return out;
}

TEST(GatherInOrder, GivesTheSerialListForAnyGrain) {
  for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(1000), std::size_t(100003)})
    for (std::size_t grain : {std::size_t(0), std::size_t(1), std::size_t(3), std::size_t(64), std::size_t(1) << 20}) {
      const std::vector<std::size_t> got =
          gather_in_order<std::size_t>(n, grain, [](std::size_t b, std::size_t e, std::vector<std::size_t>& out) {
            for (std::size_t i = b; i < e; ++i)
              if (i % 3 == 0) {
                out.push_back(i);
                if (i % 2 == 0) out.push_back(i + 1);
              }
          });
      EXPECT_EQ(got, serial(n)) << "n " << n << " grain " << grain;
    }
}

TEST(GatherInOrder, EveryIndexIsVisitedOnceInRangesOfTheGrain) {
  const std::size_t n = 10001, grain = 100;
  std::vector<int> visits(n, 0);
  const std::vector<std::size_t> starts =
      gather_in_order<std::size_t>(n, grain, [&](std::size_t b, std::size_t e, std::vector<std::size_t>& out) {
        EXPECT_EQ(b % grain, 0u);
        EXPECT_EQ(e, b + grain < n ? b + grain : n);
        for (std::size_t i = b; i < e; ++i) ++visits[i];
        out.push_back(b);
      });
  EXPECT_EQ(visits, std::vector<int>(n, 1));
  ASSERT_EQ(starts.size(), (n + grain - 1) / grain);
  for (std::size_t c = 0; c < starts.size(); ++c) EXPECT_EQ(starts[c], c * grain);
}

}  // namespace
}  // namespace skelform
