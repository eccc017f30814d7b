#include "sim_bridge/internal/mujoco_model.h"

#include <cstring>
#include <mutex>

#include "common/yaml_reader.h"

namespace burrow::sim::internal {

ModelPtr CompileMjcf(const std::string& mjcf, const std::string& source_name) {
  static std::mutex parser_mutex;
  const std::lock_guard<std::mutex> lock(parser_mutex);

  constexpr const char* kFileName = "burrow_generated.xml";
  // mjVFS holds fixed arrays of about 2 MB: heap, not stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kFileName, static_cast<int>(mjcf.size())) != 0) {
    throw common::ConfigError(source_name + ": cannot create the in-memory MJCF file");
  }
  const int index = mj_findFileVFS(vfs.get(), kFileName);
  std::memcpy(vfs->filedata[index], mjcf.data(), mjcf.size());

  char error[1024] = "";
  mjModel* model = mj_loadXML(kFileName, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (model == nullptr) {
    throw common::ConfigError(source_name + ": MuJoCo rejected the generated model: " + error);
  }
  return ModelPtr(model);
}

}  // namespace burrow::sim::internal
