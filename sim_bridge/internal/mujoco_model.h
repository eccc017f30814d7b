#pragma once
// Owning handles for MuJoCo's C objects and the in-memory MJCF loader. Load time only.

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

namespace burrow::sim::internal {

struct ModelDeleter {
  void operator()(mjModel* model) const { mj_deleteModel(model); }
};
struct DataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Compiles MJCF text held in memory (through MuJoCo's virtual file system, no temp file). Throws
// common::ConfigError "<source_name>: MuJoCo rejected the generated model: <reason>" on failure.
// Serialised internally: the 2.2.2 XML parser is not documented as thread-safe.
ModelPtr CompileMjcf(const std::string& mjcf, const std::string& source_name);

// A geom that never moves: on the world body or a body welded to it (no joint on the way, not a
// mocap body) — the scene's, never the robot's. Real-time safe.
inline bool IsStaticGeom(const mjModel* m, int geom) {
  const int body = m->geom_bodyid[geom];
  return m->body_weldid[body] == 0 && m->body_mocapid[body] < 0;
}

}  // namespace burrow::sim::internal
