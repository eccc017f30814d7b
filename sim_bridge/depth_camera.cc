#include "sim_bridge/depth_camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace burrow::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

int CheckedSite(const mjModel* model, int site_id) {
  if (site_id < 0 || site_id >= model->nsite) {
    throw std::invalid_argument("DepthCamera: no such site id " + std::to_string(site_id));
  }
  return site_id;
}

}  // namespace

DepthCamera::DepthCamera(const mjModel* model, int site_id, const std::array<mjtByte, mjNGROUP>& geom_groups,
                         const CameraOptions& options, std::uint64_t seed, PipeDepthGeoms pipe)
    : site_id_(CheckedSite(model, site_id)),
      options_(options),
      caster_(model, geom_groups, pipe),
      noise_(seed, internal::RandomStream::kCameraNoise) {
  intrinsics_.width = options.width;
  intrinsics_.height = options.height;
  intrinsics_.cx = options.width / 2.0;
  intrinsics_.cy = options.height / 2.0;
  intrinsics_.fx = intrinsics_.cx / std::tan(options.hfov_deg * kDegToRad / 2);
  intrinsics_.fy = intrinsics_.cy / std::tan(options.vfov_deg * kDegToRad / 2);
  const std::size_t pixels = static_cast<std::size_t>(options.width) * options.height;
  rays_.resize(3 * pixels);
  depth_mm_.assign(pixels, 0);
  std::size_t i = 0;
  for (int v = 0; v < options.height; ++v) {
    for (int u = 0; u < options.width; ++u) {
      // Image right is camera -y, image down is camera -z; rays through pixel centres.
      rays_[i++] = 1.0;
      rays_[i++] = -(u + 0.5 - intrinsics_.cx) / intrinsics_.fx;
      rays_[i++] = -(v + 0.5 - intrinsics_.cy) / intrinsics_.fy;
    }
  }
}

void DepthCamera::Render(const mjData* data) {
  const mjtNum* origin = data->site_xpos + 3 * site_id_;
  const mjtNum* r = data->site_xmat + 9 * site_id_;  // row-major, columns = camera axes in world
  const std::size_t pixels = depth_mm_.size();
  for (std::size_t p = 0; p < pixels; ++p) {
    const double* c = &rays_[3 * p];
    const mjtNum direction[3] = {r[0] * c[0] + r[1] * c[1] + r[2] * c[2],
                                 r[3] * c[0] + r[4] * c[1] + r[5] * c[2],
                                 r[6] * c[0] + r[7] * c[1] + r[8] * c[2]};
    // direction has unit forward component, so the ray parameter is Z directly.
    double z = caster_.Cast(data, origin, direction);
    if (z >= 0.0 && options_.noise_per_m2 > 0.0) {
      z += options_.noise_per_m2 * z * z * noise_.Normal();
    }
    const bool valid = z >= options_.min_range && z <= options_.max_range;
    depth_mm_[p] = valid ? static_cast<std::uint16_t>(std::lround(std::fmin(z * 1000.0, 65535.0)))
                         : static_cast<std::uint16_t>(0);
  }
}

}  // namespace burrow::sim
