// burrow-ctl: sends one command to a running burrow-controller and prints the reply.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "controller/control_socket.h"

int main(int argc, char** argv) {
  CLI::App app{
      "burrow-ctl: talk to a running burrow-controller through its control socket.\n"
      "Commands: stand_up | walk | stand | lie_down | damp | passive | velocity VX VY WZ | status"};
  std::string socket_path = "/tmp/burrow-controller-0.sock";
  std::vector<std::string> words;
  int timeout_ms = 2000;
  app.add_option("-s,--socket", socket_path, "the controller's --control-socket path");
  app.add_option("--timeout-ms", timeout_ms, "how long to wait for the reply");
  app.add_option("command", words, "the command and its arguments")->required();
  CLI11_PARSE(app, argc, argv);
  std::string command;
  for (const auto& w : words) command += (command.empty() ? "" : " ") + w;
  try {
    const std::string reply = burrow::controller::SendControlCommand(socket_path, command, timeout_ms);
    std::printf("%s\n", reply.c_str());
    return reply.rfind("error", 0) == 0 ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "burrow-ctl: %s\n", e.what());
    return 2;
  }
}
