#include "sim_bridge/depth_camera.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "shipped_scenarios.h"
#include "sim_bridge/internal/mujoco_model.h"
#include "sim_bridge/robot_mjcf.h"
#include "sim_bridge/sim_robot.h"

namespace burrow::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A camera site at the origin looking along +x and a wall facing it at x = distance; a box of
// kGroupRobot right beside the camera stands for the robot's own body.
internal::ModelPtr WallScene(double distance) {
  const std::string xml =
      "<mujoco><worldbody>"
      "<site name=\"camera\" pos=\"0 0 1\"/>"
      "<geom name=\"wall\" type=\"box\" pos=\"" +
      std::to_string(distance + 0.05) +
      " 0 1\" size=\"0.05 40 40\"/>"
      "<geom name=\"own_body\" type=\"box\" group=\"" +
      std::to_string(kGroupRobot) +
      "\" pos=\"0.05 0 1\" size=\"0.02 0.02 0.02\"/>"
      "</worldbody></mujoco>";
  return internal::CompileMjcf(xml, "depth_camera_test");
}

class WallCamera {
 public:
  WallCamera(double distance, const CameraOptions& options)
      : model_(WallScene(distance)), data_(mj_makeData(model_.get())) {
    mj_forward(model_.get(), data_.get());
    std::array<mjtByte, mjNGROUP> groups{};
    groups[kGroupWorldVisible] = 1;
    camera_ = std::make_unique<DepthCamera>(model_.get(), 0, groups, options, 11, PipeDepthGeoms{});
  }
  const std::vector<std::uint16_t>& Render() {
    camera_->Render(data_.get());
    return camera_->depth_mm();
  }
  const DepthCamera& camera() const { return *camera_; }

 private:
  internal::ModelPtr model_;
  internal::DataPtr data_;
  std::unique_ptr<DepthCamera> camera_;
};

TEST(DepthCamera, IntrinsicsFollowFromResolutionAndFieldOfView) {
  const WallCamera wall(1.0, CameraOptions{});
  const auto& k = wall.camera().intrinsics();
  EXPECT_EQ(k.width, 424);
  EXPECT_EQ(k.height, 240);
  EXPECT_NEAR(k.fx, 212.0 / std::tan(87.0 / 2 * kPi / 180), 1e-9);
  EXPECT_NEAR(k.fy, 120.0 / std::tan(58.0 / 2 * kPi / 180), 1e-9);
}

TEST(DepthCamera, WallFacingTheCameraReadsItsDistanceInEveryPixel) {
  // Z (not range along the ray) is constant over a plane parallel to the image plane; the box of
  // the robot's group in front of the lens must not be seen.
  WallCamera wall(1.234, CameraOptions{});
  const auto& depth = wall.Render();
  ASSERT_EQ(depth.size(), 424u * 240u);
  for (const auto value : depth) ASSERT_EQ(value, 1234);
}

TEST(DepthCamera, NearerThanMinRangeReadsZero) {
  CameraOptions options;
  options.min_range = 0.11;
  WallCamera wall(0.08, options);
  for (const auto value : wall.Render()) ASSERT_EQ(value, 0);
}

TEST(DepthCamera, FartherThanMaxRangeReadsZero) {
  CameraOptions options;
  options.max_range = 3.0;
  WallCamera wall(3.5, options);
  for (const auto value : wall.Render()) ASSERT_EQ(value, 0);
}

TEST(DepthCamera, NoiseGrowsWithTheSquareOfDepth) {
  CameraOptions options;
  options.noise_per_m2 = 0.01;  // stddev 0.04 m at 2 m
  WallCamera wall(2.0, options);
  const auto& depth = wall.Render();
  double sum = 0.0, sum_sq = 0.0;
  for (const auto value : depth) {
    const double z = value / 1000.0;
    sum += z;
    sum_sq += z * z;
  }
  const double n = static_cast<double>(depth.size());
  const double mean = sum / n;
  const double stddev = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 2.0, 0.001);
  EXPECT_NEAR(stddev, 0.04, 0.002);
}

TEST(DepthCamera, SeesThroughThePipeEntranceOntoTheInnerWall) {
  // The robot stands on the platform; the centre ray passes the entrance plane inside the inner
  // radius and must end on the inner circle, not on the depth cylinder's cap.
  SimRobot robot(testing::PipeScenario());
  const auto& camera = robot.RenderDepth();
  const auto& pipe = robot.scene().pipe;
  const mjData* d = robot.data();
  const int site = mj_name2id(robot.model(), mjOBJ_SITE, kCameraSite);
  const double* o = d->site_xpos + 3 * site;
  const double* r = d->site_xmat + 9 * site;
  const auto& k = camera.intrinsics();
  const int u = k.width / 2, v = k.height / 2;
  const double c[3] = {1.0, -(u + 0.5 - k.cx) / k.fx, -(v + 0.5 - k.cy) / k.fy};
  double dir[3];
  for (int i = 0; i < 3; ++i) dir[i] = r[3 * i] * c[0] + r[3 * i + 1] * c[1] + r[3 * i + 2] * c[2];
  // Far root of |(y, z - axis_z)| = radius along o + t * dir.
  const double a = dir[1] * dir[1] + dir[2] * dir[2];
  const double b = 2 * (o[1] * dir[1] + (o[2] - pipe.axis_z) * dir[2]);
  const double cc = o[1] * o[1] + (o[2] - pipe.axis_z) * (o[2] - pipe.axis_z) - pipe.radius * pipe.radius;
  const double t = (-b + std::sqrt(b * b - 4 * a * cc)) / (2 * a);
  ASSERT_GT(o[0] + t * dir[0], pipe.x_start) << "the centre ray must land inside the pipe";
  EXPECT_NEAR(camera.depth_mm()[v * k.width + u] / 1000.0, t, 0.0006);
}

}  // namespace
}  // namespace burrow::sim
