#pragma once
// Test helper: policy bundles around the probe graphs of make_runtime_fixtures.py, written into a
// directory per test, and the Go2 they are loaded for. Shared by the policy, depth and controller
// tests.

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "common/robot_model.h"

namespace burrow::policy::testing {

inline const std::string kProbeFixtures = std::string(BURROW_BINARY_DIR) + "/tests/policy_fixtures";

// The Go2 of config/robots/go2/robot.yaml, loaded once.
inline const common::RobotModel& Robot() {
  static const common::RobotModel robot =
      common::RobotModel::FromConfig(std::string(BURROW_SOURCE_DIR) + "/config/robots/go2/robot.yaml");
  return robot;
}

// Writes `yaml` as <TempDir>/<prefix><test name>/policy.yaml. Returns the directory.
inline std::string WriteBundleYaml(const std::string& prefix, const std::string& yaml) {
  const std::string dir =
      ::testing::TempDir() + "/" + prefix + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/policy.yaml") << yaml;
  return dir;
}

// A probe bundle: the lines every probe bundle shares (name, 50 Hz, the 12 joints in SDK order,
// default pose, gains) followed by `body` (action, observations, stages, ...), written by
// WriteBundleYaml. Returns the directory.
inline std::string WriteProbeBundle(const std::string& prefix, const std::string& body) {
  return WriteBundleYaml(prefix,
                         "name: probe\ncontrol_hz: 50\n"
                         "joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint, FL_hip_joint,\n"
                         "  FL_thigh_joint, FL_calf_joint, RR_hip_joint, RR_thigh_joint,\n"
                         "  RR_calf_joint, RL_hip_joint, RL_thigh_joint, RL_calf_joint]\n"
                         "default_pose: {hip: 0.0, thigh: 0.8, calf: -1.5}\n"
                         "kp: 20\nkd: 0.5\n" +
                             body);
}

// The pieces of a bundle with one depth stage: the depth probe (pixels = the first 12 values of
// the image, runs = how often it ran) on a 12 x 8 camera with nearest resampling, no crop,
// [0, 2] m, whose 12 pixels the slice-probe actor returns as its action.
// `camera_extra` adds keys to the camera block (e.g. ", horizontal_fov_deg: 63.0").
inline std::string DepthProbeBlock(const std::string& camera_extra = "") {
  return "depth:\n"
         "  camera: {width: 12, height: 8" +
         camera_extra +
         "}\n"
         "  size: {height: 8, width: 12}\n"
         "  interpolation: nearest\n"
         "  invalid_fill: far_clip\n"
         "  clip_m: [0.0, 2.0]\n";
}
inline const std::string kDepthProbeObservations =
    "observations:\n  - name: policy\n    terms:\n"
    "      - {type: stage_output, from: encoder.pixels, size: 12}\n"
    "      - {type: stage_output, from: encoder.runs, size: 1}\n"
    "      - {type: constant, values: [0, 0]}\n";
// `rate`: a rate_hz line for the depth stage, or "".
inline std::string DepthProbeStages(const std::string& rate = "rate_hz: 10") {
  return "stages:\n"
         "  - name: encoder\n    model: " +
         kProbeFixtures + "/depth_probe.onnx\n" + (rate.empty() ? "" : "    " + rate + "\n") +
         "    inputs: {depth: depth.image}\n"
         "    recurrent: [{input: runs_in, output: runs_out}]\n"
         "  - name: actor\n    model: " +
         kProbeFixtures + "/slice_probe_15.onnx\n    inputs: {obs: observation.policy}\n";
}
// All of it, with the action scaled by `action_scale`.
inline std::string DepthProbeBody(double action_scale, const std::string& camera_extra = "") {
  return "action: {from: actor.actions, scale: " + std::to_string(action_scale) + ", clip: 100}\n" +
         DepthProbeBlock(camera_extra) + kDepthProbeObservations + DepthProbeStages();
}

}  // namespace burrow::policy::testing
