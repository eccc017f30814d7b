#include "sim_bridge/depth_camera.h"

#include <cmath>
#include <stdexcept>

namespace burrow::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

}  // namespace

DepthCamera::DepthCamera(const mjModel* model, int site_id, const std::array<mjtByte, mjNGROUP>& geom_groups,
                         const CameraOptions& options, std::uint64_t seed, PipeDepthGeoms pipe)
    : model_(model),
      site_id_(site_id),
      options_(options),
      pipe_(pipe),
      seed_(seed),
      noise_(seed, internal::RandomStream::kCameraNoise) {
  if (site_id < 0 || site_id >= model->nsite) {
    throw std::invalid_argument("DepthCamera: no such site id " + std::to_string(site_id));
  }
  for (int g = 0; g < model->ngeom; ++g) {
    const int group = model->geom_group[g];
    if (group < 0 || group >= mjNGROUP || !geom_groups[group]) continue;
    if (model->geom_type[g] == mjGEOM_MESH || model->geom_type[g] == mjGEOM_HFIELD) {
      throw std::invalid_argument("DepthCamera: geom " + std::to_string(g) +
                                  " is a mesh or height field; only primitives are ray cast");
    }
    visible_geoms_.push_back(g);
  }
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
    double z = CastThroughOpenings(data, origin, direction);
    if (z >= 0.0 && options_.noise_per_m2 > 0.0) {
      z += options_.noise_per_m2 * z * z * noise_.Normal();
    }
    const bool valid = z >= options_.min_range && z <= options_.max_range;
    depth_mm_[p] = valid ? static_cast<std::uint16_t>(std::lround(std::fmin(z * 1000.0, 65535.0)))
                         : static_cast<std::uint16_t>(0);
  }
}

double DepthCamera::Cast(const mjData* data, const mjtNum from[3], const mjtNum direction[3], int skip_geom,
                         int* geom) const {
  double nearest = -1.0;
  *geom = -1;
  const double length_sq =
      direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2];
  for (const int g : visible_geoms_) {
    if (g == skip_geom) continue;
    // Bounding-sphere cull (planes have rbound 0: never culled).
    const double rbound = model_->geom_rbound[g];
    if (rbound > 0.0) {
      const mjtNum* c = data->geom_xpos + 3 * g;
      const double v[3] = {c[0] - from[0], c[1] - from[1], c[2] - from[2]};
      const double along = v[0] * direction[0] + v[1] * direction[1] + v[2] * direction[2];
      const double dist_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
      if (dist_sq > rbound * rbound &&
          (along < 0.0 || dist_sq - along * along / length_sq > rbound * rbound)) {
        continue;
      }
    }
    const double t = mju_rayGeom(data->geom_xpos + 3 * g, data->geom_xmat + 9 * g, model_->geom_size + 3 * g,
                                 from, direction, model_->geom_type[g]);
    if (t >= 0.0 && (nearest < 0.0 || t < nearest)) {
      nearest = t;
      *geom = g;
    }
  }
  return nearest;
}

double DepthCamera::CastThroughOpenings(const mjData* data, const mjtNum origin[3],
                                        const mjtNum direction[3]) const {
  // A hit within this distance of an end plane is on the cap.
  constexpr double kCapTolerance = 1e-6;
  // A ray passes at most through the entrance and the exit.
  constexpr int kMaxOpenings = 2;
  mjtNum from[3] = {origin[0], origin[1], origin[2]};
  double travelled = 0.0;
  for (int opening = 0; opening <= kMaxOpenings; ++opening) {
    // From inside the inner cylinder its far wall always comes before the outer one.
    const bool inside = pipe_.inner_geom >= 0 && from[0] > pipe_.x_start && from[0] < pipe_.x_end &&
                        std::hypot(from[1], from[2] - pipe_.axis_z) < pipe_.radius;
    int geom = -1;
    const double t = Cast(data, from, direction, inside ? pipe_.outer_geom : -1, &geom);
    if (t < 0.0) return -1.0;
    if (geom != pipe_.inner_geom && geom != pipe_.outer_geom) return travelled + t;
    const double hit[3] = {from[0] + t * direction[0], from[1] + t * direction[1],
                           from[2] + t * direction[2]};
    const bool on_cap =
        std::fabs(hit[0] - pipe_.x_start) < kCapTolerance || std::fabs(hit[0] - pipe_.x_end) < kCapTolerance;
    if (!on_cap || std::hypot(hit[1], hit[2] - pipe_.axis_z) >= pipe_.radius) {
      return travelled + t;
    }
    // Through the opening: continue just past the cap plane.
    const double nudge = 2 * kCapTolerance / std::fmax(std::fabs(direction[0]), 1e-9);
    travelled += t + nudge;
    for (int k = 0; k < 3; ++k) from[k] = hit[k] + nudge * direction[k];
  }
  return -1.0;
}

}  // namespace burrow::sim
