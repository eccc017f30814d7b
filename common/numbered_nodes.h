#pragma once
// NumberedNodes: the device nodes of a directory named <prefix><number> (video2, event10), in
// numeric order, as the kernel numbers them. Shared by V4L2 camera and evdev gamepad discovery.
// Reads the directory and allocates: configure time or a rescan thread, not the real-time path.

#include <string>
#include <vector>

namespace burrow::common {

// Paths (directory + "/" + name) of the entries of `directory` whose name is `prefix` followed by a
// digit, sorted by the number after the prefix (video2 before video10). Empty if `directory`
// cannot be read.
std::vector<std::string> NumberedNodes(const std::string& directory, const std::string& prefix);

}  // namespace burrow::common
