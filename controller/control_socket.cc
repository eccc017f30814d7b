#include "controller/control_socket.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "common/monotonic_clock.h"

namespace burrow::controller {
namespace {

sockaddr_un Address(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof address.sun_path)
    throw std::runtime_error("control socket path too long: " + path);
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

}  // namespace

ControlSocket::ControlSocket(const std::string& path) : path_(path) {
  const sockaddr_un address = Address(path);
  fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("control socket " + path + ": " + std::strerror(errno));
  unlink(path.c_str());  // a socket file left by a previous run
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const std::string why = std::strerror(errno);
    close(fd_);
    throw std::runtime_error("control socket " + path + ": cannot bind: " + why);
  }
  thread_ = std::thread(&ControlSocket::SocketMain, this);
}

ControlSocket::~ControlSocket() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  close(fd_);
  unlink(path_.c_str());
}

Request ControlSocket::PopRequest() {
  Request request = Request::kNone;
  requests_.TryPop(&request);
  return request;
}

std::string ControlSocket::Handle(const std::string& line) {
  std::istringstream in(line);
  std::string verb;
  in >> verb;
  for (int r = static_cast<int>(Request::kStandUp); r < static_cast<int>(Request::kCount); ++r) {
    if (verb == ToString(static_cast<Request>(r))) {
      return requests_.TryPush(static_cast<Request>(r)) ? "ok" : "error: request queue full";
    }
  }
  if (verb == "velocity") {
    TimedVelocity v;
    in >> v.velocity.vx >> v.velocity.vy >> v.velocity.wz;
    if (!in || !std::isfinite(v.velocity.vx) || !std::isfinite(v.velocity.vy) ||
        !std::isfinite(v.velocity.wz)) {
      return "error: expected 'velocity <vx> <vy> <wz>' with three finite numbers";
    }
    v.receive_ns = common::MonotonicNs();
    velocity_.Write(v);
    return "ok";
  }
  if (verb == "status") {
    StatusSnapshot s;
    if (status_.Read(&s) == 0) return "{\"running\": false}";
    std::ostringstream out;
    out << "{\"running\": true, \"time_s\": " << s.time_s << ", \"mode\": \"" << ToString(s.mode)
        << "\", \"cycles\": " << s.cycles << ", \"safety_flags\": " << s.safety_flags
        << ", \"interventions\": " << s.interventions << ", \"intervention_counts\": {";
    const char* separator = "";
    for (int bit = 0; bit < kSafetyFlagCount; ++bit) {
      if (s.intervention_counts[bit] == 0) continue;
      out << separator << "\"" << SafetyFlagName(bit) << "\": " << s.intervention_counts[bit];
      separator = ", ";
    }
    out << "}, \"state_age_s\": " << s.state_age_s
        << ", \"velocity\": [" << s.velocity.vx << ", " << s.velocity.vy << ", " << s.velocity.wz
        << "], \"compute_us_max\": " << s.compute_us_max << ", \"overruns\": " << s.overruns
        << ", \"depth_age_s\": ";
    if (std::isfinite(s.depth_age_s)) {
      out << s.depth_age_s;
    } else {
      out << "null";
    }
    out << "}";
    return out.str();
  }
  return "error: unknown command '" + verb +
         "' (expected stand_up, walk, stand, lie_down, damp, passive, velocity, status)";
}

std::string FormatStatusLine(const StatusSnapshot& s) {
  char text[256];
  int n = std::snprintf(text, sizeof text, "%7.1f s  %-8s v %5.2f %5.2f %5.2f  state %5.1f ms", s.time_s,
                        ToString(s.mode), s.velocity.vx, s.velocity.vy, s.velocity.wz, s.state_age_s * 1e3);
  if (std::isfinite(s.depth_age_s))
    n += std::snprintf(text + n, sizeof text - n, "  depth %4.0f ms", s.depth_age_s * 1e3);
  std::string line(text,
                   static_cast<std::size_t>(std::max(0, std::min(n, static_cast<int>(sizeof text) - 1))));
  line += "  interventions " + std::to_string(s.interventions);
  std::string flags;
  for (int bit = 0; bit < kSafetyFlagCount; ++bit) {
    if (s.safety_flags & (1u << bit)) flags += (flags.empty() ? "" : ",") + std::string(SafetyFlagName(bit));
  }
  if (!flags.empty()) line += " (" + flags + ")";
  std::snprintf(text, sizeof text, "  cycle max %.0f us", s.compute_us_max);
  return line + text;
}

void ControlSocket::SocketMain() {
  char buffer[256];
  while (!stop_.load()) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    sockaddr_un peer{};
    socklen_t peer_size = sizeof peer;
    const ssize_t n =
        recvfrom(fd_, buffer, sizeof buffer - 1, 0, reinterpret_cast<sockaddr*>(&peer), &peer_size);
    if (n <= 0) continue;
    buffer[n] = '\0';
    std::string line(buffer);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    const std::string reply = Handle(line);
    if (peer_size > sizeof(sa_family_t)) {
      sendto(fd_, reply.data(), reply.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&peer), peer_size);
    }
  }
}

std::string SendControlCommand(const std::string& path, const std::string& command, int timeout_ms) {
  const sockaddr_un server = Address(path);
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  // Bind to an abstract address so the controller can reply.
  sockaddr_un self{};
  self.sun_family = AF_UNIX;
  const std::string name =
      "burrow-ctl-" + std::to_string(getpid()) + "-" + std::to_string(common::MonotonicNs());
  std::memcpy(self.sun_path + 1, name.c_str(), name.size());
  const socklen_t self_size = static_cast<socklen_t>(sizeof(sa_family_t) + 1 + name.size());
  std::string reply;
  std::string error;
  if (bind(fd, reinterpret_cast<const sockaddr*>(&self), self_size) != 0) {
    error = std::string("bind: ") + std::strerror(errno);
  } else if (sendto(fd, command.data(), command.size(), 0, reinterpret_cast<const sockaddr*>(&server),
                    sizeof server) < 0) {
    error = "cannot reach the controller at " + path + ": " + std::strerror(errno);
  } else {
    pollfd p{fd, POLLIN, 0};
    char buffer[1024];
    if (poll(&p, 1, timeout_ms) <= 0) {
      error = "no reply from the controller at " + path + " within " + std::to_string(timeout_ms) + " ms";
    } else {
      const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
      reply.assign(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
    }
  }
  close(fd);
  if (!error.empty()) throw std::runtime_error(error);
  return reply;
}

}  // namespace burrow::controller
