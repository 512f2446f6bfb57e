// AvailableMemoryBytes reads /proc/meminfo (and a cgroup limit) on Linux.
#include "core/util/available_memory.h"

#include "gtest/gtest.h"

namespace kplan {
namespace {

TEST(AvailableMemoryTest, ReadsAPositiveBoundOnLinux) {
  const int64_t bytes = AvailableMemoryBytes();
  EXPECT_GT(bytes, int64_t{1} << 20);  // more than a MiB on any test machine
}

}  // namespace
}  // namespace kplan
