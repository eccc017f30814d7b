#include "common/numbered_nodes.h"

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/drivers/camera/temp_dir.h"

namespace burrow::common {
namespace {

using drivers::camera::testing::ScopedTempDir;

void Touch(const ScopedTempDir& dir, const std::vector<std::string>& names) {
  for (const std::string& name : names) std::ofstream(dir / name) << "";
}

TEST(NumberedNodes, SortsByTheNumberNotTheName) {
  ScopedTempDir dir;
  Touch(dir, {"event10", "event2", "event0", "event1"});
  EXPECT_EQ(NumberedNodes(dir.path(), "event"),
            (std::vector<std::string>{dir / "event0", dir / "event1", dir / "event2", dir / "event10"}));
}

TEST(NumberedNodes, SkipsNamesWithoutADigitAfterThePrefix) {
  ScopedTempDir dir;
  Touch(dir, {"event3", "event", "eventX", "even", "mouse0", "xevent1"});
  EXPECT_EQ(NumberedNodes(dir.path(), "event"), (std::vector<std::string>{dir / "event3"}));
}

TEST(NumberedNodes, KeepsOnlyTheGivenPrefix) {
  ScopedTempDir dir;
  Touch(dir, {"video1", "event0", "v4l-subdev0"});
  EXPECT_EQ(NumberedNodes(dir.path(), "video"), (std::vector<std::string>{dir / "video1"}));
  EXPECT_EQ(NumberedNodes(dir.path(), "event"), (std::vector<std::string>{dir / "event0"}));
}

TEST(NumberedNodes, AnEmptyOrMissingDirectoryHasNoNodes) {
  ScopedTempDir dir;
  EXPECT_TRUE(NumberedNodes(dir.path(), "event").empty());
  EXPECT_TRUE(NumberedNodes(dir / "missing", "event").empty());
}

}  // namespace
}  // namespace burrow::common
