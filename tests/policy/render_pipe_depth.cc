// Test helper for the depth golden tests: renders burrow-sim's simulated D435 in the shipped pipe
// scenario (config/scenarios/pipe.yaml) and writes what a camera source would hand over.
//
//   render_pipe_depth OUT_DIR
// writes, for the robot standing at the pipe entrance (`entrance`) and 3 m inside (`inside`):
//   OUT_DIR/pipe_<where>.png   16-bit depth, mm, 0 = no depth
//   OUT_DIR/pipe_<where>.json  {"width", "height", "fx", "depth_unit_m"}

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim_bridge/sim_robot.h"

namespace {

void Render(const std::string& out_dir, const std::string& where, double spawn_x) {
  burrow::sim::Scenario scenario =
      burrow::sim::Scenario::FromFile(std::string(BURROW_SOURCE_DIR) + "/config/scenarios/pipe.yaml");
  scenario.robot.spawn_x = spawn_x;
  scenario.camera.noise_per_m2 = 0.01;  // stereo-like noise, so values are not all on a smooth surface
  burrow::sim::SimRobot robot(scenario);
  const burrow::sim::DepthCamera& camera = robot.RenderDepth();
  const auto& k = camera.intrinsics();
  cv::Mat image(k.height, k.width, CV_16UC1, const_cast<std::uint16_t*>(camera.depth_mm().data()));
  const std::string stem = out_dir + "/pipe_" + where;
  if (!cv::imwrite(stem + ".png", image)) throw std::runtime_error("cannot write " + stem + ".png");
  std::ofstream json(stem + ".json");
  json.precision(17);
  json << "{\"width\": " << k.width << ", \"height\": " << k.height << ", \"fx\": " << k.fx
       << ", \"depth_unit_m\": 0.001}\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: %s OUT_DIR\nRenders the pipe scenario's depth camera (see the source).\n",
                 argv[0]);
    return argc == 2 ? 0 : 2;
  }
  try {
    Render(argv[1], "entrance", 0.0);
    Render(argv[1], "inside", 4.0);  // the platform is centred on 0 and 2 m long: 3 m into the pipe
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_pipe_depth: %s\n", e.what());
    return 1;
  }
  return 0;
}
