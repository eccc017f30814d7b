// burrow_sim_py: sim_bridge's BatchEnv for Python training code (tools/train). Every array of the
// env is a numpy view on the env's own buffer (no copy; its data pointer never changes, and the
// view keeps the env alive); step() takes the PD targets as a float32 array (any other numeric
// array is converted once) and releases the GIL while the worlds step. Bad input raises: a wrong
// shape, a NaN target or an out-of-bounds gain is a ValueError naming world and joint, an unknown
// randomisation key a KeyError, a scenario error a RuntimeError with the file and key.
// DepthPreprocessor is policy/'s own, built from a bundle's depth spec as the controller builds it,
// so training images come from the code path the robot runs (tools/train/student.py).
// Reference: docs/sim.md, "Batch environment".

#include <algorithm>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "common/robot_model.h"
#include "policy/bundle.h"
#include "policy/depth_preprocessor.h"
#include "sim_bridge/batch_env.h"

namespace py = pybind11;

namespace burrow::sim {
namespace {

py::dtype DtypeOf(ElementType type) {
  switch (type) {
    case ElementType::kFloat32:
      return py::dtype::of<float>();
    case ElementType::kUint8:
      return py::dtype::of<std::uint8_t>();
    case ElementType::kUint16:
      return py::dtype::of<std::uint16_t>();
    case ElementType::kInt32:
      return py::dtype::of<std::int32_t>();
  }
  throw std::logic_error("unknown element type");
}

// A numpy view of one of the env's arrays; `owner` (the Python env) stays alive as its base.
py::array View(const BatchEnv& env, const ArrayView& view, py::handle owner) {
  const py::dtype dtype = DtypeOf(view.type);
  std::vector<py::ssize_t> shape{env.num_worlds()};
  for (const int extent : view.shape) shape.push_back(extent);
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = dtype.itemsize();
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = stride;
    stride *= shape[k];
  }
  py::array array(dtype, shape, strides, view.data, owner);
  if (!view.writable) array.attr("setflags")(py::arg("write") = false);
  return array;
}

Range ToRange(const py::handle value, const std::string& key) {
  const auto pair = value.cast<std::vector<double>>();
  if (pair.size() != 2) throw py::value_error("randomisation['" + key + "'] must be a pair (lo, hi)");
  return {pair[0], pair[1]};
}

// Strict: every key must be one of DomainRandomisation's fields.
DomainRandomisation ToRandomisation(const py::dict& values) {
  DomainRandomisation r;
  for (const auto& item : values) {
    const std::string key = item.first.cast<std::string>();
    const py::handle value = item.second;
    if (key == "radius") {
      r.radius = ToRange(value, key);
    } else if (key == "obstacle_count") {
      const auto pair = value.cast<std::vector<int>>();
      if (pair.size() != 2) throw py::value_error("randomisation['obstacle_count'] must be a pair (lo, hi)");
      r.obstacle_count = std::array<int, 2>{pair[0], pair[1]};
    } else if (key == "ground_friction") {
      r.ground_friction = ToRange(value, key);
    } else if (key == "wall_friction") {
      r.wall_friction = ToRange(value, key);
    } else if (key == "added_base_mass") {
      r.added_base_mass = ToRange(value, key);
    } else if (key == "motor_strength") {
      r.motor_strength = ToRange(value, key);
    } else if (key == "spawn_yaw") {
      r.spawn_yaw = ToRange(value, key);
    } else if (key == "camera_position_jitter") {
      r.camera_position_jitter = value.cast<double>();
    } else if (key == "camera_pitch") {
      r.camera_pitch = ToRange(value, key);
    } else if (key == "camera_noise_per_m2") {
      r.camera_noise_per_m2 = ToRange(value, key);
    } else {
      throw py::key_error(
          "randomisation: unknown key '" + key +
          "' (known: radius, obstacle_count, ground_friction, wall_friction, added_base_mass, "
          "motor_strength, spawn_yaw, camera_position_jitter, camera_pitch, camera_noise_per_m2)");
    }
  }
  return r;
}

// None: disabled; a dict: enabled, its keys (all optional) BatchOptions::StandUp's fields.
BatchOptions::StandUp ToStandUp(const py::object& values) {
  using StandUp = BatchOptions::StandUp;
  static const std::pair<const char*, double StandUp::*> kNumbers[] = {
      {"passive_s", &StandUp::passive_s},
      {"tuck_s", &StandUp::tuck_s},
      {"stand_up_s", &StandUp::stand_up_s},
      {"stand_s", &StandUp::stand_s},
      {"max_target_step", &StandUp::max_target_step},
      {"joint_limit_margin", &StandUp::joint_limit_margin}};
  StandUp up;
  if (values.is_none()) return up;
  up.enabled = true;
  for (const auto& item : values.cast<py::dict>()) {
    const std::string key = item.first.cast<std::string>();
    if (key == "tuck_pose") {
      up.tuck_pose = item.second.cast<std::string>();
      continue;
    }
    const auto* number = std::find_if(std::begin(kNumbers), std::end(kNumbers),
                                      [&](const auto& entry) { return key == entry.first; });
    if (number == std::end(kNumbers)) {
      throw py::key_error("stand_up: unknown key '" + key +
                          "' (known: tuck_pose, passive_s, tuck_s, stand_up_s, stand_s, max_target_step, "
                          "joint_limit_margin)");
    }
    up.*(number->second) = item.second.cast<double>();
  }
  return up;
}

std::string StepErrorText(const BatchEnv& env, const StepError& error, const float* q_des) {
  const std::string where = "world " + std::to_string(error.world);
  const int k = error.world * common::kNumJoints + error.joint;
  const auto value = [&](const char* array) {
    return std::to_string(static_cast<const float*>(env.FindArray(array)->data)[k]);
  };
  switch (error.kind) {
    case StepError::Kind::kTarget:
      return "step: q_des[" + std::to_string(error.world) + ", " + std::to_string(error.joint) +
             "] is not finite (" + std::to_string(q_des[k]) + ")";
    case StepError::Kind::kGain:
      return "step: " + where + ", joint " + std::to_string(error.joint) + ": kp " + value("kp") + " / kd " +
             value("kd") + " outside [0, " + std::to_string(env.scenario().robot.motors.max_kp) + "] / [0, " +
             std::to_string(env.scenario().robot.motors.max_kd) + "] (robot.motors bounds)";
    case StepError::Kind::kCommand:
      return "step: " + where + ": target_speed or heading is not finite";
    case StepError::Kind::kNone:
      break;
  }
  return "step: ok";
}

// Scalar, sequence of per-index values, or None.
template <typename T>
std::vector<std::optional<T>> PerIndex(const py::object& values, std::size_t count, const char* name) {
  std::vector<std::optional<T>> out(count);
  if (values.is_none()) return out;
  if (py::isinstance<py::sequence>(values) || py::isinstance<py::array>(values)) {
    const auto list = values.cast<std::vector<T>>();
    if (list.size() != count) {
      throw py::value_error(std::string("reset: ") + name + " has " + std::to_string(list.size()) +
                            " values for " + std::to_string(count) + " worlds");
    }
    for (std::size_t k = 0; k < count; ++k) out[k] = list[k];
  } else {
    const T value = values.cast<T>();
    for (auto& entry : out) entry = value;
  }
  return out;
}

std::unique_ptr<BatchEnv> MakeEnv(const std::optional<std::string>& scenario_file,
                                  const std::optional<std::string>& scenario_yaml,
                                  const std::string& scenario_name, int num_worlds, int threads,
                                  double control_hz, double episode_length_s, bool privileged, bool depth,
                                  std::uint64_t seed, const py::dict& randomisation,
                                  const std::optional<std::vector<double>>& scan_x,
                                  const std::optional<std::vector<double>>& scan_y, double scan_range,
                                  const std::string& settle_pose, double settle_kp, double settle_kd,
                                  const py::object& stand_up) {
  if (scenario_file.has_value() == scenario_yaml.has_value()) {
    throw py::value_error("BatchEnv: give exactly one of scenario_file and scenario_yaml");
  }
  const Scenario scenario = scenario_file ? Scenario::FromFile(*scenario_file)
                                          : Scenario::FromString(*scenario_yaml, scenario_name);
  BatchOptions options;
  options.num_worlds = num_worlds;
  options.threads = threads;
  options.control_hz = control_hz;
  options.episode_length_s = episode_length_s;
  options.privileged = privileged;
  options.depth = depth;
  options.seed = seed;
  options.randomisation = ToRandomisation(randomisation);
  if (scan_x) options.scan.x = *scan_x;
  if (scan_y) options.scan.y = *scan_y;
  options.scan.range = scan_range;
  options.settle_pose = settle_pose;
  options.settle_kp = settle_kp;
  options.settle_kd = settle_kd;
  options.stand_up = ToStandUp(stand_up);
  return std::make_unique<BatchEnv>(scenario, options);
}

// policy::DepthPreprocessor of a bundle's `depth:` spec, loaded through LoadPolicyBundle.
class BundleDepthPreprocessor {
 public:
  BundleDepthPreprocessor(const std::string& bundle_dir, const std::string& robot_description)
      : bundle_(policy::LoadPolicyBundle(bundle_dir, common::RobotModel::FromConfig(robot_description))),
        preprocessor_(SpecOf(bundle_)) {}

  py::array_t<float> Process(
      const py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>& counts,
      double depth_unit_m) {
    const policy::DepthSpec& spec = preprocessor_.spec();
    if (counts.ndim() != 2) {
      throw py::value_error("DepthPreprocessor.process: " + bundle_.file +
                            ": depth must be a 2-D [height, width] "
                            "uint16 array, got " +
                            std::to_string(counts.ndim()) + " dimensions");
    }
    const int height = static_cast<int>(counts.shape(0));
    const int width = static_cast<int>(counts.shape(1));
    py::array_t<float> out({spec.output_height, spec.output_width});
    const std::uint16_t* frame = counts.data();
    float* image = out.mutable_data();
    policy::DepthFrameStats stats;
    {
      py::gil_scoped_release release;
      stats = preprocessor_.Process(frame, width, height, depth_unit_m, image);
    }
    if (stats.status == policy::DepthFrameStatus::kWrongSize) {
      throw py::value_error("DepthPreprocessor.process: " + bundle_.file + ": depth.camera is " +
                            std::to_string(spec.camera_width) + " x " + std::to_string(spec.camera_height) +
                            ", the frame is " + std::to_string(width) + " x " + std::to_string(height));
    }
    if (stats.status != policy::DepthFrameStatus::kOk) {
      throw py::value_error("DepthPreprocessor.process: depth_unit_m " + std::to_string(depth_unit_m) + ": " +
                            policy::ToString(stats.status));
    }
    return out;
  }

  void Reset() { preprocessor_.Reset(); }
  const policy::DepthSpec& spec() const { return preprocessor_.spec(); }
  const std::string& file() const { return bundle_.file; }

 private:
  static const policy::DepthSpec& SpecOf(const policy::PolicyBundle& bundle) {
    if (!bundle.has_depth) throw py::value_error(bundle.file + ": no `depth:` block (not a depth policy)");
    return bundle.depth;
  }

  const policy::PolicyBundle bundle_;
  policy::DepthPreprocessor preprocessor_;
};

}  // namespace
}  // namespace burrow::sim

PYBIND11_MODULE(burrow_sim_py, module) {
  using burrow::sim::BatchEnv;
  module.doc() =
      "burrow-sim's batch environment: N independent MuJoCo Go2 worlds stepped together, each the same "
      "SimRobot the DDS simulator runs. Arrays are numpy views on the env's buffers (docs/sim.md).";
  py::register_exception<burrow::common::ConfigError>(module, "ConfigError", PyExc_RuntimeError);

  py::class_<BatchEnv> env(module, "BatchEnv");
  env.def(py::init(&burrow::sim::MakeEnv), py::arg("scenario_file") = py::none(),
          py::arg("scenario_yaml") = py::none(), py::arg("scenario_name") = "scenario_yaml",
          py::arg("num_worlds") = 16, py::arg("threads") = 1, py::arg("control_hz") = 50.0,
          py::arg("episode_length_s") = 20.0, py::arg("privileged") = true, py::arg("depth") = false,
          py::arg("seed") = 0, py::arg("randomisation") = py::dict(), py::arg("scan_x") = py::none(),
          py::arg("scan_y") = py::none(), py::arg("scan_range") = 1.0, py::arg("settle_pose") = "stand",
          py::arg("settle_kp") = 60.0, py::arg("settle_kd") = 5.0, py::arg("stand_up") = py::none(),
          "Builds num_worlds worlds from a scenario file (or YAML text, relative paths resolved against "
          "scenario_name) and resets each. randomisation: dict of ranges, see docs/sim.md. settle_*: the "
          "stance reset(settle_s=...) holds (a robot description pose, N*m/rad, N*m*s/rad). stand_up: None "
          "(the stance held from the spawn) or a dict (keys tuck_pose, passive_s, tuck_s, stand_up_s, "
          "stand_s, max_target_step, joint_limit_margin; all optional): a settled episode first stands up "
          "as burrow-controller's Passive, StandUp and Stand do.");
  env.def(
      "step",
      [](BatchEnv& self, py::array_t<float, py::array::c_style | py::array::forcecast> q_des) {
        if (q_des.ndim() != 2 || q_des.shape(0) != self.num_worlds() ||
            q_des.shape(1) != burrow::common::kNumJoints) {
          std::string got = "(";
          for (py::ssize_t k = 0; k < q_des.ndim(); ++k)
            got += (k ? ", " : "") + std::to_string(q_des.shape(k));
          throw py::value_error("step: q_des must have shape (" + std::to_string(self.num_worlds()) +
                                ", 12), got " + got + ")");
        }
        burrow::sim::StepError error;
        {
          py::gil_scoped_release release;
          error = self.Step(q_des.data());
        }
        if (error) throw py::value_error(burrow::sim::StepErrorText(self, error, q_des.data()));
      },
      py::arg("q_des"),
      "One control step of every world: q_des [N, 12] joint targets, rad, SDK order (float32; other dtypes "
      "are converted once), with the kp, kd, target_speed and heading arrays. Raises ValueError (nothing "
      "advanced) for a wrong shape, a non-finite target or speed/heading, or a gain outside robot.motors.");
  env.def(
      "reset",
      [](BatchEnv& self, const py::object& indices, const py::object& seeds, const py::object& radius,
         const py::object& obstacle_count, const py::object& entrance_height, const py::object& wall_friction,
         const py::object& settle_s) {
        std::vector<int> worlds;
        if (indices.is_none()) {
          for (int i = 0; i < self.num_worlds(); ++i) worlds.push_back(i);
        } else if (py::isinstance<py::sequence>(indices) || py::isinstance<py::array>(indices)) {
          worlds = indices.cast<std::vector<int>>();  // e.g. np.flatnonzero(env.done)
        } else {
          worlds.push_back(indices.cast<int>());
        }
        for (const int world : worlds) {
          if (world < 0 || world >= self.num_worlds()) {
            throw py::index_error("reset: world " + std::to_string(world) + " outside [0, " +
                                  std::to_string(self.num_worlds()) + ")");
          }
        }
        const auto seed = burrow::sim::PerIndex<std::uint64_t>(seeds, worlds.size(), "seeds");
        const auto r = burrow::sim::PerIndex<double>(radius, worlds.size(), "radius");
        const auto count = burrow::sim::PerIndex<int>(obstacle_count, worlds.size(), "obstacle_count");
        const auto entrance = burrow::sim::PerIndex<double>(entrance_height, worlds.size(), "entrance_height");
        const auto wall = burrow::sim::PerIndex<double>(wall_friction, worlds.size(), "wall_friction");
        const auto settle = burrow::sim::PerIndex<double>(settle_s, worlds.size(), "settle_s");
        if (seeds.is_none() && !(radius.is_none() && obstacle_count.is_none() && entrance_height.is_none() &&
                                 wall_friction.is_none() && settle_s.is_none())) {
          throw py::value_error(
              "reset: radius / obstacle_count / entrance_height / wall_friction / settle_s need seeds");
        }
        py::gil_scoped_release release;
        for (std::size_t k = 0; k < worlds.size(); ++k) {
          if (seed[k]) {
            self.Reset(worlds[k], *seed[k], {r[k], count[k], entrance[k], wall[k], settle[k].value_or(0.0)});
          } else {
            self.Reset(worlds[k]);
          }
        }
      },
      py::arg("indices") = py::none(), py::arg("seeds") = py::none(), py::arg("radius") = py::none(),
      py::arg("obstacle_count") = py::none(), py::arg("entrance_height") = py::none(),
      py::arg("wall_friction") = py::none(), py::arg("settle_s") = py::none(),
      "New episodes for the given worlds (all by default), drawn from their seeds (default: seed + world + "
      "N * episode); radius, obstacle_count, entrance_height (m) and wall_friction (scalar or per index) "
      "override the randomisation's draws and the scenario's values; settle_s (s, scalar or per index) holds "
      "the settle stance first, as burrow-controller's Stand before Walk.");

  const auto& catalogue = BatchEnv::ArrayCatalogue();
  for (std::size_t k = 0; k < catalogue.size(); ++k) {
    env.def_property_readonly(
        catalogue[k].first,
        [k](const py::object& self) {
          const BatchEnv& e = self.cast<const BatchEnv&>();
          return burrow::sim::View(e, e.arrays()[k], self);
        },
        catalogue[k].second);
  }
  env.def_property_readonly("num_worlds", &BatchEnv::num_worlds);
  env.def_property_readonly("physics_steps_per_control", &BatchEnv::physics_steps_per_control);
  env.def_property_readonly("control_period", &BatchEnv::control_period, "s");
  env.def_property_readonly(
      "timestep", [](const BatchEnv& self) { return self.scenario().timestep; }, "s");
  env.def_property_readonly("rebuilds", &BatchEnv::rebuilds, "worlds recompiled by reset() so far");
  env.def_property_readonly(
      "joint_position_limits",
      [](const BatchEnv& self) {
        py::array_t<double> limits({burrow::common::kNumJoints, 2});
        auto out = limits.mutable_unchecked<2>();
        const auto& joints = self.world(0).robot().limits();
        for (int j = 0; j < burrow::common::kNumJoints; ++j) {
          out(j, 0) = joints[j].position_min;
          out(j, 1) = joints[j].position_max;
        }
        return limits;
      },
      "[12, 2] the robot description's joint position limits (min, max), rad, SDK order");
  env.def_property_readonly("scan_x", [](const BatchEnv& self) { return self.options().scan.x; });
  env.def_property_readonly("scan_y", [](const BatchEnv& self) { return self.options().scan.y; });
  env.def_property_readonly("reward_names", [](const BatchEnv&) {
    std::vector<std::string> names;
    for (int t = 0; t < static_cast<int>(burrow::sim::RewardTerm::kCount); ++t) {
      names.emplace_back(burrow::sim::RewardTermName(static_cast<burrow::sim::RewardTerm>(t)));
    }
    return names;
  });
  env.def_property_readonly("done_reasons", [](const BatchEnv&) {
    py::dict reasons;
    for (int r = 0; r <= static_cast<int>(burrow::sim::DoneReason::kSimFailure); ++r) {
      reasons[burrow::sim::DoneReasonName(static_cast<burrow::sim::DoneReason>(r))] = r;
    }
    return reasons;
  });
  env.def_property_readonly(
      "camera_intrinsics",
      [](const BatchEnv& self) -> py::object {
        const burrow::sim::DepthCamera* camera = self.world(0).camera();
        if (!camera) return py::none();
        const auto& k = camera->intrinsics();
        py::dict out;
        out["width"] = k.width;
        out["height"] = k.height;
        out["fx"] = k.fx;
        out["fy"] = k.fy;
        out["cx"] = k.cx;
        out["cy"] = k.cy;
        out["min_range"] = camera->options().min_range;
        out["max_range"] = camera->options().max_range;
        return std::move(out);
      },
      "the depth camera's pinhole intrinsics (px) and range (m), or None without depth");

  using burrow::sim::BundleDepthPreprocessor;
  py::class_<BundleDepthPreprocessor> depth(module, "DepthPreprocessor");
  depth.def(
      py::init<const std::string&, const std::string&>(), py::arg("bundle_dir"), py::arg("robot_description"),
      "policy::DepthPreprocessor of the bundle's `depth:` spec; the bundle is loaded (and validated) by "
      "burrow's bundle loader against the robot description YAML. ConfigError names the file and key.");
  depth.def(
      "process", &BundleDepthPreprocessor::Process, py::arg("depth"), py::arg("depth_unit_m"),
      "One frame: depth [camera height, camera width] uint16 counts (0 = no depth), metres per count -> "
      "float32 [output height, output width], the image the policy's encoder gets (smoothing and delay "
      "carry over between calls). ValueError for another frame size or a bad unit.");
  depth.def("reset", &BundleDepthPreprocessor::Reset, "forget smoothing and delayed frames (a new episode)");
  depth.def_property_readonly("file", &BundleDepthPreprocessor::file, "the bundle's policy.yaml");
  depth.def_property_readonly(
      "camera_size",
      [](const BundleDepthPreprocessor& self) {
        return std::make_pair(self.spec().camera_width, self.spec().camera_height);
      },
      "(width, height) px the spec expects");
  depth.def_property_readonly(
      "output_size",
      [](const BundleDepthPreprocessor& self) {
        return std::make_pair(self.spec().output_height, self.spec().output_width);
      },
      "(height, width) of process()'s image");
  depth.def_property_readonly("delay_frames",
                              [](const BundleDepthPreprocessor& self) { return self.spec().delay_frames; });
  depth.def_property_readonly("temporal_alpha",
                              [](const BundleDepthPreprocessor& self) { return self.spec().temporal_alpha; });
}
