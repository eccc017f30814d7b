// burrow-controller: the onboard real-time controller of the Go2.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "controller/preflight_check.h"

int main(int argc, char** argv) {
  CLI::App app{
      "burrow-controller: runs a policy bundle on a Unitree Go2 (or on burrow-sim) at the rate the "
      "bundle declares, behind a safety supervisor."};
  std::string config_path;
  bool check_only = false;
  app.add_option("config", config_path, "deploy config YAML (config/deploy/go2.yaml, config/deploy/sim.yaml)")
      ->required();
  app.add_flag("--check", check_only,
               "validate the deploy config, robot description and policy bundle without commanding "
               "anything; prints a checklist, exit code 1 if any check fails");
  CLI11_PARSE(app, argc, argv);

  const bool ok = burrow::controller::PrintChecklist(burrow::controller::RunPreflightChecks(config_path));
  if (check_only || !ok) return ok ? 0 : 1;
  std::fprintf(stderr,
               "burrow-controller: the control loop is not part of this build yet; only --check is "
               "available.\n");
  return 2;
}
