#pragma once
// DepthFrame: one Z16 depth image with the camera model and the two times it carries.
//
// Memory model: `data` is owned by the caller, who reserves width * height once before the first
// frame (ReserveFrame); every source fills it with assign/resize within that capacity, so filling a
// frame of the reserved size never allocates.
//
// Pixel convention: pixel (u, v) covers [u, u + 1) x [v, v + 1), so its centre is (u + 0.5, v + 0.5)
// and a centred principal point is (width / 2, height / 2) — the convention of sim_bridge's
// simulated D435 (sim_bridge/depth_camera.cc), so real and simulated frames mean the same thing.

#include <cstdint>
#include <string>
#include <vector>

namespace burrow::drivers::camera {

// Pinhole camera model, px.
struct CameraIntrinsics {
  int width = 0;              // px
  int height = 0;             // px
  double fx = 0.0, fy = 0.0;  // px, focal lengths
  double cx = 0.0, cy = 0.0;  // px, principal point
};

bool operator==(const CameraIntrinsics& a, const CameraIntrinsics& b);
inline bool operator!=(const CameraIntrinsics& a, const CameraIntrinsics& b) { return !(a == b); }

struct DepthFrame {
  CameraIntrinsics intrinsics;
  double depth_unit_m = 0.001;  // m per count; value * depth_unit_m = Z along the optical axis
  // ns in the source's clock: V4L2 = the driver's CLOCK_MONOTONIC buffer timestamp, DDS = the
  // sender's stamp_ns (simulated time for burrow-sim), replay = as recorded.
  std::int64_t capture_time_ns = 0;
  std::int64_t receive_time_ns = 0;  // CLOCK_MONOTONIC (common::MonotonicNs) at hand-over
  std::uint64_t sequence = 0;        // increasing per source; a repeat means a frozen stream
  std::vector<std::uint16_t> data;   // height x width, row-major Z16 counts; 0 = no depth
};

// Reserves `frame`'s data for width x height pixels (configure time; allocates).
void ReserveFrame(const CameraIntrinsics& intrinsics, DepthFrame* frame);

// "" if `k` is usable (size 1..kMaxFrameSide px, finite positive fx and fy, finite cx and cy),
// else what is wrong ("fx = nan is not a finite positive focal length").
std::string IntrinsicsProblem(const CameraIntrinsics& k);
// The same for a depth unit (finite and positive).
std::string DepthUnitProblem(double depth_unit_m);

// Largest width or height any source accepts, px (the D435's largest depth mode is 1280x720).
inline constexpr int kMaxFrameSide = 4096;

}  // namespace burrow::drivers::camera
