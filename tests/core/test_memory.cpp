// The memory limit of a run (core/memory.hpp): by default 80 % of the memory this process may use,
// or run.max_memory_GB; an estimate above it is an InputError naming what, the estimate and the limit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "core/memory.hpp"

using namespace lungdose;

TEST(Memory, DefaultLimitIsAShareOfTheAvailableMemory) {
  set_memory_limit(0);
  const double avail = available_memory_bytes();
  ASSERT_GT(avail, 0) << "neither sysconf nor the cgroup gives the memory";
  EXPECT_DOUBLE_EQ(memory_limit().bytes, kDefaultMemoryShare * avail);
  EXPECT_NE(memory_limit().origin.find("80 %"), std::string::npos) << memory_limit().origin;
  EXPECT_NE(memory_limit().origin.find("run.max_memory_GB"), std::string::npos) << memory_limit().origin;
}

TEST(Memory, CaseKeySetsTheLimitAndEstimatesAboveItAreRefused) {
  set_memory_limit(2);
  EXPECT_EQ(memory_limit().bytes, 2e9);
  EXPECT_NO_THROW(check_memory(1.9e9, "test", "detail", "advice"));
  try {
    check_memory(3e9, "flow: the stored solution", "1000 steps", "raise flow.time_step_ms");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "flow: the stored solution needs about 3 GB (1000 steps), more than the memory limit of 2 GB (run.max_memory_GB = 2); "
              "raise flow.time_step_ms");
  }
  // An estimate that overflowed (inf) or is undefined (NaN) never passes.
  EXPECT_THROW(check_memory(std::numeric_limits<double>::infinity(), "x", "", ""), InputError);
  EXPECT_THROW(check_memory(std::nan(""), "x", "", ""), InputError);
  set_memory_limit(0);
}
