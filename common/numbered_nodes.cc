#include "common/numbered_nodes.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <utility>

#include <dirent.h>

namespace burrow::common {

std::vector<std::string> NumberedNodes(const std::string& directory, const std::string& prefix) {
  std::vector<std::pair<long, std::string>> nodes;
  if (DIR* dir = opendir(directory.c_str())) {
    while (const dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      // name[prefix.size()] is '\0' when the name is the bare prefix.
      if (name.compare(0, prefix.size(), prefix) != 0 ||
          !std::isdigit(static_cast<unsigned char>(name[prefix.size()])))
        continue;
      nodes.emplace_back(std::strtol(name.c_str() + prefix.size(), nullptr, 10), directory + "/" + name);
    }
    closedir(dir);
  }
  std::sort(nodes.begin(), nodes.end());
  std::vector<std::string> paths;
  paths.reserve(nodes.size());
  for (auto& node : nodes) paths.push_back(std::move(node.second));
  return paths;
}

}  // namespace burrow::common
