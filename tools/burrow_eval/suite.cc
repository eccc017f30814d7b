#include "tools/burrow_eval/suite.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "common/yaml_reader.h"
#include "controller/deploy_config.h"
#include "sim_bridge/scenario.h"
#include "sim_bridge/dds_bridge.h"
#include "sim_bridge/sim_robot.h"

namespace burrow::eval {

namespace {

using common::ConfigError;
using common::YamlReader;

std::string AbsolutePath(const std::string& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

// A row's value of a key: the row's own, else the suite's `defaults`, else the built-in one.
class RowFields {
 public:
  RowFields(const YamlReader& row, const YamlReader* defaults) : row_(row), defaults_(defaults) {}

  const YamlReader* Source(const std::string& key) const {
    if (row_.Has(key)) return &row_;
    if (defaults_ != nullptr && defaults_->Has(key)) return defaults_;
    return nullptr;
  }
  template <typename T>
  T InRange(const std::string& key, T lo, T hi, const T& fallback) const {
    const YamlReader* source = Source(key);
    return source == nullptr ? fallback : source->GetInRange<T>(key, lo, hi);
  }
  template <typename T>
  T Required(const std::string& key, T lo, T hi) const {
    const YamlReader* source = Source(key);
    if (source == nullptr) row_.Fail(key, "required (in the row or in defaults)");
    return source->GetInRange<T>(key, lo, hi);
  }
  std::string Path(const std::string& key, const std::string& fallback) const {
    const YamlReader* source = Source(key);
    if (source == nullptr) return fallback;
    // Absolute, so trial files written elsewhere still point at the right place.
    return AbsolutePath(source->ResolvePath(source->Get<std::string>(key)));
  }
  const YamlReader& row() const { return row_; }

 private:
  const YamlReader& row_;
  const YamlReader* defaults_;
};

constexpr double kHuge = 1e6;

// The policy a row runs: --policy, else its own (or the defaults') `policy`, else the deploy
// config's; a directory without a policy.yaml fails here, naming the row and where the path came from.
std::string RowPolicy(const RowFields& fields, const std::string& row_name, const SuiteOverrides& overrides,
                      const std::string& deploy_file, const std::string& deploy_policy) {
  const std::string own = fields.Path("policy", "");  // read even when overridden: a known key
  std::string policy = deploy_policy;
  std::string origin = "the policy of the deploy config " + deploy_file;
  if (!overrides.policy.empty()) {
    policy = AbsolutePath(overrides.policy);
    origin = "--policy";
  } else if (!own.empty()) {
    policy = own;
    origin = fields.Source("policy") == &fields.row() ? "the row's policy" : "defaults.policy";
  }
  if (!std::filesystem::is_regular_file(std::filesystem::path(policy) / "policy.yaml")) {
    const char* why = std::filesystem::is_directory(policy) ? "it has no policy.yaml" : "no such directory";
    fields.row().Fail("policy",
                      "row '" + row_name + "': no policy bundle at " + policy + " (" + origin + "): " + why);
  }
  return policy;
}

CommandProfile ReadCommand(const YamlReader& yaml) {
  CommandProfile command;
  const std::string mode = yaml.Get<std::string>("mode", "walk");
  if (mode != "walk" && mode != "stand") yaml.Fail("mode", "expected 'walk' or 'stand', got '" + mode + "'");
  command.walk = mode == "walk";
  if (yaml.Has("keyframes")) {
    if (yaml.Has("vx") || yaml.Has("vy") || yaml.Has("wz")) {
      yaml.Fail("keyframes", "give either a constant vx/vy/wz or keyframes, not both");
    }
    for (const YamlReader& entry : yaml.ChildList("keyframes")) {
      CommandKeyframe frame;
      frame.t = entry.GetInRange("t", 0.0, kHuge);
      frame.vx = entry.GetInRange("vx", -5.0, 5.0, 0.0);
      frame.vy = entry.GetInRange("vy", -5.0, 5.0, 0.0);
      frame.wz = entry.GetInRange("wz", -5.0, 5.0, 0.0);
      entry.RejectUnknownKeys();
      if (command.keyframes.empty() && frame.t != 0.0) entry.Fail("t", "the first keyframe must be at t = 0");
      if (!command.keyframes.empty() && frame.t <= command.keyframes.back().t) {
        entry.Fail("t", "keyframe times must increase");
      }
      command.keyframes.push_back(frame);
    }
    if (command.keyframes.empty()) yaml.Fail("keyframes", "needs at least one keyframe");
  } else {
    CommandKeyframe frame;
    frame.vx = yaml.GetInRange("vx", -5.0, 5.0, command.walk ? 0.5 : 0.0);
    frame.vy = yaml.GetInRange("vy", -5.0, 5.0, 0.0);
    frame.wz = yaml.GetInRange("wz", -5.0, 5.0, 0.0);
    command.keyframes.push_back(frame);
  }
  command.heading_hold = yaml.Get<bool>("heading_hold", command.heading_hold);
  command.heading_gain = yaml.GetInRange("heading_gain", 0.0, 20.0, command.heading_gain);
  command.heading_max_rate = yaml.GetInRange("heading_max_rate", 0.0, 5.0, command.heading_max_rate);
  command.centering_gain = yaml.GetInRange("centering_gain", 0.0, 20.0, command.centering_gain);
  yaml.RejectUnknownKeys();
  return command;
}

Row ReadRow(const YamlReader& yaml, const YamlReader* defaults, const SuiteOverrides& overrides,
            const std::string& deploy_file, const std::string& deploy_policy) {
  const RowFields fields(yaml, defaults);
  Row row;
  row.name = yaml.Get<std::string>("name");
  const YamlReader* world_source = fields.Source("world");
  const std::string world = world_source == nullptr ? "pipe" : world_source->Get<std::string>("world");
  if (world != "flat" && world != "pipe") {
    (world_source != nullptr ? *world_source : yaml).Fail("world", "expected 'flat' or 'pipe', got '" + world + "'");
  }
  row.world = world == "flat" ? WorldKind::kFlat : WorldKind::kPipe;
  row.scenario = fields.Path("scenario", "");
  if (row.scenario.empty()) yaml.Fail("scenario", "required (in the row or in defaults): the base scenario YAML");
  row.policy = RowPolicy(fields, row.name, overrides, deploy_file, deploy_policy);
  if (row.world == WorldKind::kPipe) {
    row.radius_m = fields.Required("radius", 0.05, 5.0);
    row.length_m = fields.InRange("length", 0.5, 100.0, row.length_m);
    row.obstacles = fields.InRange("obstacles", 0, 4, row.obstacles);
    row.entrance_height_m = fields.InRange("entrance_height", 0.0, 1.0, row.entrance_height_m);
    row.friction = fields.InRange("wall_friction", 0.0, 5.0, row.friction);
  } else {
    row.finish_x_m = fields.Required("finish_x", 0.1, 1000.0);
    row.friction = fields.InRange("floor_friction", 0.0, 5.0, 0.8);
  }
  if (const YamlReader* source = fields.Source("pushes")) {
    const YamlReader pushes = source->Child("pushes");
    row.push_interval_s = pushes.GetInRange("interval_s", 0.0, kHuge);
    row.push_max_velocity = pushes.GetInRange("max_velocity", 0.0, 10.0, row.push_max_velocity);
    pushes.RejectUnknownKeys();
  }
  if (const YamlReader* source = fields.Source("spawn_jitter")) {
    const YamlReader jitter = source->Child("spawn_jitter");
    row.spawn_jitter_x_m = jitter.GetInRange("x", 0.0, 1.0, 0.0);
    row.spawn_jitter_y_m = jitter.GetInRange("y", 0.0, 0.2, 0.0);
    jitter.RejectUnknownKeys();
  }
  row.camera_noise_per_m2 = fields.InRange("camera_noise", 0.0, 1.0, row.camera_noise_per_m2);
  row.frame_drop = fields.InRange("frame_drop", 0.0, 1.0, row.frame_drop);
  row.trials = fields.InRange("trials", 1, 10000, row.trials);
  if (overrides.trials > 0) row.trials = overrides.trials;
  row.seed = static_cast<std::uint64_t>(
      fields.InRange<std::int64_t>("seed", 0, std::numeric_limits<std::int32_t>::max(), 1));
  row.timeout_s = fields.InRange("timeout_s", 1.0, kHuge, row.timeout_s);
  row.stuck_s = fields.InRange("stuck_s", 0.5, kHuge, row.stuck_s);
  row.stuck_progress_m = fields.InRange("stuck_progress_m", 0.0, 10.0, row.stuck_progress_m);
  row.fall_height_m = fields.InRange("fall_height", 0.0, 1.0, sim::kFallHeight);
  row.fall_tilt_rad = fields.InRange("fall_tilt", 0.0, M_PI, sim::kFallTilt);
  if (const YamlReader* source = fields.Source("video")) row.video = source->Get<bool>("video");
  if (const YamlReader* source = fields.Source("command")) {
    row.command = ReadCommand(source->Child("command"));
  } else {
    row.command.keyframes.push_back(CommandKeyframe{0.0, 0.5, 0.0, 0.0});
  }
  yaml.RejectUnknownKeys();
  return row;
}

Suite Read(const YamlReader& yaml, const SuiteOverrides& overrides) {
  Suite suite;
  suite.source = yaml.file();
  suite.name = yaml.Get<std::string>("name");
  suite.description = yaml.Get<std::string>("description", "");
  suite.deploy = AbsolutePath(yaml.ResolvePath(yaml.Get<std::string>("deploy")));
  const std::string deploy_policy = AbsolutePath(controller::LoadDeployConfig(suite.deploy).policy);
  const std::string mode = yaml.Get<std::string>("mode", "lockstep");
  if (mode != "lockstep" && mode != "realtime") {
    yaml.Fail("mode", "expected 'lockstep' or 'realtime', got '" + mode + "'");
  }
  suite.pace = mode == "realtime" ? SimPace::kRealtime : SimPace::kLockstep;
  std::unique_ptr<YamlReader> defaults;
  if (yaml.Has("defaults")) defaults = std::make_unique<YamlReader>(yaml.Child("defaults"));
  const std::vector<YamlReader> rows = yaml.ChildList("rows");
  if (rows.empty()) yaml.Fail("rows", "needs at least one row");
  for (const YamlReader& entry : rows) {
    Row row = ReadRow(entry, defaults.get(), overrides, suite.deploy, deploy_policy);
    for (const Row& other : suite.rows) {
      if (other.name == row.name) entry.Fail("name", "'" + row.name + "' names two rows");
    }
    // The simulator's own checks (obstacles taller than the pipe, a pipe the robot cannot fit in,
    // ...) before anything is spawned: the world is built once here.
    try {
      const sim::SimRobot world(sim::Scenario::FromString(TrialScenarioYaml(row, row.seed, OperatorPlan{}), row.scenario));
    } catch (const std::exception& e) {  // ConfigError, or MuJoCo refusing the generated model
      entry.Fail("name", "row '" + row.name + "' makes a scenario burrow-sim rejects: " + e.what());
    }
    suite.rows.push_back(std::move(row));
  }
  if (defaults) defaults->RejectUnknownKeys();
  yaml.RejectUnknownKeys();
  return suite;
}

std::string Absolute(const std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);
  return (p.is_absolute() ? p : std::filesystem::path(base_dir) / p).lexically_normal().string();
}

}  // namespace

CommandKeyframe CommandProfile::At(double t) const {
  CommandKeyframe current = keyframes.front();
  for (const CommandKeyframe& frame : keyframes) {
    if (frame.t > t) break;
    current = frame;
  }
  return current;
}

Suite Suite::FromFile(const std::string& path, const SuiteOverrides& overrides) {
  return Read(YamlReader::FromFile(path), overrides);
}

Suite Suite::FromString(const std::string& text, const std::string& name, const SuiteOverrides& overrides) {
  return Read(YamlReader::FromString(text, name), overrides);
}

std::string TrialScenarioYaml(const Row& row, std::uint64_t seed, const OperatorPlan& plan) {
  YAML::Node scenario;
  try {
    scenario = YAML::LoadFile(row.scenario);
  } catch (const YAML::Exception& e) {
    throw ConfigError(row.scenario + ": cannot read the base scenario: " + e.what());
  }
  const std::string base_dir = std::filesystem::path(row.scenario).parent_path().string();
  scenario["seed"] = seed;
  if (scenario["robot"] && scenario["robot"]["description"]) {
    scenario["robot"]["description"] = Absolute(scenario["robot"]["description"].as<std::string>(), base_dir);
  }
  YAML::Node world = scenario["world"];
  if (row.world == WorldKind::kFlat) {
    world = YAML::Node(YAML::NodeType::Map);
    world["type"] = "flat";
    world["friction"] = row.friction;
  } else {
    if (!world || !world["type"] || world["type"].as<std::string>() != "pipe") {
      world = YAML::Node(YAML::NodeType::Map);
      world["type"] = "pipe";
    }
    world["radius"] = row.radius_m;
    world["length"] = row.length_m;
    // The paper's wall: 0.2 static / 0.1 dynamic; MuJoCo uses one coefficient (docs/sim.md).
    world["friction_static"] = row.friction;
    world["friction_dynamic"] = row.friction / 2.0;
    world["obstacles"]["count"] = row.obstacles;
    if (row.entrance_height_m >= 0.0) world["entrance_height"] = row.entrance_height_m;
  }
  scenario["world"] = world;
  if (row.spawn_jitter_x_m >= 0.0) {
    scenario["robot"]["spawn_jitter"]["x"] = row.spawn_jitter_x_m;
    scenario["robot"]["spawn_jitter"]["y"] = row.spawn_jitter_y_m;
  }
  if (row.camera_noise_per_m2 >= 0.0) scenario["camera"]["noise_per_m2"] = row.camera_noise_per_m2;
  if (row.frame_drop >= 0.0) scenario["camera"]["frame_drop"] = row.frame_drop;
  if (row.push_interval_s > 0.0) {
    scenario["pushes"]["interval_s"] = row.push_interval_s;
    scenario["pushes"]["max_velocity"] = row.push_max_velocity;
  } else {
    scenario.remove("pushes");
  }
  // The remote: stand up, then (unless the row only stands) walk with the operator on the sticks.
  YAML::Node remote(YAML::NodeType::Sequence);
  const auto keyframe = [&](double t, std::vector<std::string> buttons) {
    YAML::Node frame;
    frame["t"] = t;
    if (!buttons.empty()) frame["buttons"] = buttons;
    remote.push_back(frame);
  };
  keyframe(0.5, {"l2", "a"});
  keyframe(0.8, {});
  scenario.remove("operator");
  if (row.command.walk) {
    keyframe(plan.walk_at_s, {"start"});
    keyframe(plan.walk_at_s + 0.3, {});
    YAML::Node op;
    op["start_s"] = plan.walk_at_s;
    for (const CommandKeyframe& k : row.command.keyframes) {
      YAML::Node v;
      v["t"] = k.t;
      v["vx"] = k.vx;
      v["vy"] = k.vy;
      v["wz"] = k.wz;
      op["profile"].push_back(v);
    }
    const auto range = [](const std::array<double, 2>& r) { return std::vector<double>{r[0], r[1]}; };
    op["shaping"]["vx"] = range(plan.vx_range);
    op["shaping"]["vy"] = range(plan.vy_range);
    op["shaping"]["wz"] = range(plan.wz_range);
    op["shaping"]["deadzone"] = plan.deadzone;
    op["shaping"]["expo"] = plan.expo;
    op["heading_gain"] = row.command.heading_hold ? row.command.heading_gain : 0.0;
    op["centering_gain"] = row.command.centering_gain;
    op["max_steer_rate"] = row.command.heading_max_rate;
    scenario["operator"] = op;
  }
  scenario["remote"] = remote;
  YAML::Emitter out;
  out << scenario;
  return std::string(out.c_str()) + "\n";
}

}  // namespace burrow::eval
