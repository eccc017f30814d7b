#include "drivers/camera/depth_frame.h"

#include <cmath>
#include <sstream>

namespace burrow::drivers::camera {
namespace {

bool FinitePositive(double value) { return std::isfinite(value) && value > 0.0; }

}  // namespace

bool operator==(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy;
}

void ReserveFrame(const CameraIntrinsics& intrinsics, DepthFrame* frame) {
  frame->data.reserve(static_cast<std::size_t>(intrinsics.width) *
                      static_cast<std::size_t>(intrinsics.height));
}

std::string IntrinsicsProblem(const CameraIntrinsics& k) {
  std::ostringstream problem;
  if (k.width < 1 || k.width > kMaxFrameSide || k.height < 1 || k.height > kMaxFrameSide) {
    problem << "size " << k.width << "x" << k.height << " px is outside 1.." << kMaxFrameSide;
  } else if (!FinitePositive(k.fx) || !FinitePositive(k.fy)) {
    problem << "fx = " << k.fx << ", fy = " << k.fy << " px are not finite positive focal lengths";
  } else if (!std::isfinite(k.cx) || !std::isfinite(k.cy)) {
    problem << "cx = " << k.cx << ", cy = " << k.cy << " px are not a finite principal point";
  }
  return problem.str();
}

std::string DepthUnitProblem(double depth_unit_m) {
  if (FinitePositive(depth_unit_m)) return "";
  std::ostringstream problem;
  problem << "depth unit " << depth_unit_m << " m is not finite and positive";
  return problem.str();
}

}  // namespace burrow::drivers::camera
