#pragma once
// The scenario files shipped in config/scenarios/, for tests that start from them and change a
// field or two.

#include <string>

#include "sim_bridge/scenario.h"

namespace burrow::sim::testing {

inline std::string ShippedScenarioPath(const std::string& name) {
  return std::string(BURROW_SOURCE_DIR) + "/config/scenarios/" + name;
}

inline Scenario FlatScenario() { return Scenario::FromFile(ShippedScenarioPath("flat.yaml")); }
inline Scenario PipeScenario() { return Scenario::FromFile(ShippedScenarioPath("pipe.yaml")); }

}  // namespace burrow::sim::testing
