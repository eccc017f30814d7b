#include "controller/privileged_feed.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/monotonic_clock.h"

namespace burrow::controller {
namespace dds = drivers::dds;

static_assert(policy::kMaxScanAxis == dds::kMaxScanAxis && policy::kMaxScanPoints == dds::kMaxScanPoints,
              "the policy's privileged arrays must hold the message's");

namespace {

template <typename Values>
std::string List(const Values& values, int count) {
  std::ostringstream out;
  out << "[";
  for (int i = 0; i < count; ++i) out << (i ? ", " : "") << values[i];
  return out.str() + "]";
}

}  // namespace

bool SameScanGrid(const dds::PrivilegedState& m, const policy::PrivilegedSpec& spec, std::string* why) {
  const auto same = [](const float* wire, const std::vector<double>& expected, int count) {
    if (count != static_cast<int>(expected.size())) return false;
    for (int i = 0; i < count; ++i)
      if (!(std::fabs(wire[i] - expected[i]) <= 1e-6)) return false;
    return true;
  };
  const bool ok = same(m.scan_x, spec.scan_x, m.scan_columns) && same(m.scan_y, spec.scan_y, m.scan_rows) &&
                  std::fabs(m.scan_range - spec.scan_range) <= 1e-6;
  if (!ok && why) {
    *why = "the simulator's height-scan grid x " + List(m.scan_x, m.scan_columns) + ", y " +
           List(m.scan_y, m.scan_rows) + ", range " + std::to_string(m.scan_range) +
           " is not the policy's x " + List(spec.scan_x, static_cast<int>(spec.scan_x.size())) + ", y " +
           List(spec.scan_y, static_cast<int>(spec.scan_y.size())) + ", range " + std::to_string(spec.scan_range);
  }
  return ok;
}

PrivilegedFeed::PrivilegedFeed(const dds::Participant& participant, const policy::PrivilegedSpec& spec)
    : spec_(spec), reader_(participant, dds::kTopicSimPrivileged) {}

void PrivilegedFeed::WaitFirstSample(double timeout_s) const {
  const std::int64_t deadline = common::MonotonicNs() + static_cast<std::int64_t>(timeout_s * 1e9);
  if (!reader_.WaitForNewer(0, deadline)) {
    std::ostringstream message;
    message << "the policy is simulation-only (privileged terms) and no sample arrived on "
            << dds::kTopicSimPrivileged << " within " << timeout_s
            << " s; only burrow-sim publishes it, a real robot cannot run this policy";
    throw std::runtime_error(message.str());
  }
  dds::Stamped<dds::PrivilegedState> first;
  std::string why;
  if (reader_.ReadLatest(&first) && !SameScanGrid(first.msg, spec_, &why)) throw std::runtime_error(why);
}

bool PrivilegedFeed::Read(policy::PrivilegedInput* input, std::int64_t* receive_ns) {
  if (!reader_.ReadLatest(&sample_)) return false;
  const dds::PrivilegedState& m = sample_.msg;
  if (!SameScanGrid(m, spec_)) {
    ++grid_mismatches_;
    return false;
  }
  const int points = m.scan_columns * m.scan_rows;
  input->tick = m.tick;
  input->valid = true;
  std::copy_n(m.scan_down, points, input->scan_down.begin());
  std::copy_n(m.scan_up, points, input->scan_up.begin());
  std::copy_n(m.base_lin_vel, 3, input->base_lin_vel.begin());
  std::copy_n(m.friction, 2, input->friction.begin());
  input->added_mass = m.added_mass;
  std::copy_n(m.motor_strength, common::kNumJoints, input->motor_strength.begin());
  *receive_ns = sample_.receive_ns;
  return true;
}

}  // namespace burrow::controller
