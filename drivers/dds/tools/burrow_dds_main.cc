// burrow-dds: field tool for the Go2 DDS link — what to run first when nothing moves.
//   burrow-dds [-d DOMAIN] [-n IFACE] echo|hz|list|check ...
// Everything it reports comes from the same readers and checks the controller uses.

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "drivers/dds/latest_reader.h"
#include "drivers/dds/messages.h"
#include "drivers/dds/motion_switcher.h"
#include "drivers/dds/participant.h"

namespace dds = burrow::drivers::dds;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

// Sleeps in small steps until `duration` passed or Ctrl-C; false if interrupted.
bool SleepFor(std::chrono::milliseconds duration) {
  const auto end = Clock::now() + duration;
  while (Clock::now() < end) {
    if (g_stop.load()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return !g_stop.load();
}

void Print(const dds::LowState& s) {
  const auto& imu = s.imu_state;
  std::printf("tick %u  quat(wxyz) %.3f %.3f %.3f %.3f  gyro %.3f %.3f %.3f  acc %.2f %.2f %.2f\n", s.tick,
              imu.quaternion[0], imu.quaternion[1], imu.quaternion[2], imu.quaternion[3], imu.gyroscope[0],
              imu.gyroscope[1], imu.gyroscope[2], imu.accelerometer[0], imu.accelerometer[1],
              imu.accelerometer[2]);
  static const char* kLegs[] = {"FR", "FL", "RR", "RL"};
  for (int leg = 0; leg < 4; ++leg) {
    std::printf("  %s q", kLegs[leg]);
    for (int j = 0; j < 3; ++j) std::printf(" %7.3f", s.motor_state[leg * 3 + j].q);
    std::printf("  dq");
    for (int j = 0; j < 3; ++j) std::printf(" %7.3f", s.motor_state[leg * 3 + j].dq);
    std::printf("  tau");
    for (int j = 0; j < 3; ++j) std::printf(" %6.2f", s.motor_state[leg * 3 + j].tau_est);
    std::printf("\n");
  }
  std::printf("  battery soc %u%%  %.2f V %.2f A  foot_force %d %d %d %d  crc 0x%08X\n", s.bms_state.soc,
              s.power_v, s.power_a, s.foot_force[0], s.foot_force[1], s.foot_force[2], s.foot_force[3],
              s.crc);
}

void Print(const dds::LowCmd& c) {
  std::printf("head %02X %02X level_flag %02X crc 0x%08X\n", c.head[0], c.head[1], c.level_flag, c.crc);
  for (int i = 0; i < dds::kUsedMotors; ++i) {
    const auto& m = c.motor_cmd[i];
    std::printf("  [%2d] mode %02X q %10.4g dq %10.4g kp %6.2f kd %5.2f tau %6.2f\n", i, m.mode, m.q, m.dq,
                m.kp, m.kd, m.tau);
  }
}

void Print(const dds::WirelessController& w) {
  std::printf("lx %.3f ly %.3f rx %.3f ry %.3f keys 0x%04X\n", w.lx, w.ly, w.rx, w.ry, w.keys);
}

void Print(const dds::SportModeState& s) {
  std::printf(
      "mode %u gait %u error %u  position %.3f %.3f %.3f  velocity %.3f %.3f %.3f  body_height %.3f\n",
      s.mode, s.gait_type, s.error_code, s.position[0], s.position[1], s.position[2], s.velocity[0],
      s.velocity[1], s.velocity[2], s.body_height);
}

void PrintCounters(const dds::ReaderCounters& c, std::uint32_t writers) {
  std::printf(
      "  writers %u  received %llu accepted %llu crc_failures %llu invalid %llu out_of_order %llu dropped "
      "%llu\n",
      writers, static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.accepted),
      static_cast<unsigned long long>(c.crc_failures), static_cast<unsigned long long>(c.invalid),
      static_cast<unsigned long long>(c.out_of_order), static_cast<unsigned long long>(c.dropped));
}

struct Options {
  dds::ParticipantConfig participant{0, "lo"};
  std::string topic;
  bool no_crc = false;
  int count = 0;          // echo: samples to print, 0 = until Ctrl-C
  double period_s = 1.0;  // echo / hz print period
  double duration_s = 3.0;
};

template <typename Msg>
int Echo(const dds::Participant& participant, const char* topic, const Options& opt) {
  dds::LatestReader<Msg> reader(participant, topic, dds::CheckOptions{!opt.no_crc});
  std::uint64_t last_accepted = 0;
  auto last_time = Clock::now();
  for (int printed = 0; opt.count == 0 || printed < opt.count; ++printed) {
    if (!SleepFor(std::chrono::milliseconds(static_cast<int>(opt.period_s * 1000)))) break;
    const auto now = Clock::now();
    const dds::ReaderCounters c = reader.counters();
    const double rate = (c.accepted - last_accepted) / std::chrono::duration<double>(now - last_time).count();
    last_accepted = c.accepted;
    last_time = now;
    dds::Stamped<Msg> sample;
    if (!reader.ReadLatest(&sample)) {
      std::printf("%s: no valid sample yet\n", topic);
    } else {
      std::printf("--- %s  #%llu  rate %.1f Hz  age %.1f ms\n", topic,
                  static_cast<unsigned long long>(sample.sequence), rate,
                  (NowNs() - sample.receive_ns) / 1e6);
      Print(sample.msg);
    }
    PrintCounters(c, reader.matched_writers());
    std::fflush(stdout);
  }
  return 0;
}

template <typename Msg>
int Hz(const dds::Participant& participant, const char* topic, const Options& opt) {
  dds::LatestReader<Msg> reader(participant, topic, dds::CheckOptions{!opt.no_crc});
  std::uint64_t last = 0;
  auto last_time = Clock::now();
  while (SleepFor(std::chrono::milliseconds(static_cast<int>(opt.period_s * 1000)))) {
    const auto now = Clock::now();
    const dds::ReaderCounters c = reader.counters();
    std::printf("%s: %.1f Hz valid", topic,
                (c.accepted - last) / std::chrono::duration<double>(now - last_time).count());
    PrintCounters(c, reader.matched_writers());
    std::fflush(stdout);
    last = c.accepted;
    last_time = now;
  }
  return 0;
}

// Resolves a topic given as "lowstate" or "rt/lowstate" and runs `Fn<Msg>` for its type.
template <template <typename> class Fn>
int WithTopic(const dds::Participant& participant, const Options& opt) {
  std::string name = opt.topic.rfind("rt/", 0) == 0 ? opt.topic : "rt/" + opt.topic;
  if (name == dds::kTopicLowState || name == "rt/lf/lowstate")
    return Fn<dds::LowState>::Run(participant, name.c_str(), opt);
  if (name == dds::kTopicLowCmd) return Fn<dds::LowCmd>::Run(participant, name.c_str(), opt);
  if (name == dds::kTopicWirelessController)
    return Fn<dds::WirelessController>::Run(participant, name.c_str(), opt);
  if (name == dds::kTopicSportModeState || name == "rt/lf/sportmodestate") {
    return Fn<dds::SportModeState>::Run(participant, name.c_str(), opt);
  }
  std::fprintf(stderr,
               "unknown topic '%s'; known: lowstate lf/lowstate lowcmd wirelesscontroller sportmodestate "
               "lf/sportmodestate\n",
               opt.topic.c_str());
  return 2;
}
template <typename Msg>
struct EchoFn {
  static int Run(const dds::Participant& p, const char* t, const Options& o) { return Echo<Msg>(p, t, o); }
};
template <typename Msg>
struct HzFn {
  static int Run(const dds::Participant& p, const char* t, const Options& o) { return Hz<Msg>(p, t, o); }
};

// Participants and endpoints seen through the DDS built-in discovery topics.
int List(const dds::Participant& participant, const Options& opt) {
  dds::Entity participants(
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr));
  dds::Entity publications(
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr));
  dds::Entity subscriptions(
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr));
  SleepFor(std::chrono::milliseconds(static_cast<int>(opt.duration_s * 1000)));

  dds_guid_t own{};
  dds_get_guid(participant.handle(), &own);
  std::set<std::string> peers;
  constexpr int kBatch = 64;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  const auto guid_text = [](const dds_guid_t& g) {
    char text[40];
    std::snprintf(text, sizeof(text), "%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x", g.v[0], g.v[1],
                  g.v[2], g.v[3], g.v[4], g.v[5], g.v[6], g.v[7], g.v[8], g.v[9], g.v[10], g.v[11]);
    return std::string(text);
  };
  dds_return_t n = dds_read(participants.get(), samples, infos, kBatch, kBatch);
  for (dds_return_t i = 0; i < n; ++i) {
    const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
    if (infos[i].valid_data && std::memcmp(p->key.v, own.v, 12) != 0) peers.insert(guid_text(p->key));
  }
  if (n > 0) dds_return_loan(participants.get(), samples, n);
  std::printf("participants seen (other than this one): %zu\n", peers.size());
  for (const auto& p : peers) std::printf("  %s\n", p.c_str());

  // topic -> (type, writers, readers), counting only other participants' endpoints
  std::map<std::string, std::pair<std::string, std::pair<int, int>>> topics;
  for (int kind = 0; kind < 2; ++kind) {
    const dds::Entity& reader = kind == 0 ? publications : subscriptions;
    n = dds_read(reader.get(), samples, infos, kBatch, kBatch);
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!infos[i].valid_data || std::memcmp(e->participant_key.v, own.v, 12) == 0) continue;
      auto& entry = topics[e->topic_name];
      entry.first = e->type_name;
      (kind == 0 ? entry.second.first : entry.second.second)++;
    }
    if (n > 0) dds_return_loan(reader.get(), samples, n);
  }
  std::printf("topics seen:\n");
  for (const auto& t : topics) {
    std::printf("  %-40s %-45s writers %d readers %d\n", t.first.c_str(), t.second.first.c_str(),
                t.second.second.first, t.second.second.second);
  }
  if (peers.empty()) {
    std::printf("nobody else on domain %u via %s: wrong interface/domain, robot off, or cable?\n",
                participant.config().domain_id, participant.config().network_interface.c_str());
  }
  return 0;
}

// Is the robot there, sending valid LowState, with sport mode released and nobody else on rt/lowcmd?
int Check(const dds::Participant& participant, const Options& opt) {
  int problems = 0;
  dds::LatestReader<dds::LowState> state(participant, dds::kTopicLowState, dds::CheckOptions{!opt.no_crc});
  dds::LatestReader<dds::LowCmd> commands(participant, dds::kTopicLowCmd);
  SleepFor(std::chrono::milliseconds(static_cast<int>(opt.duration_s * 1000)));
  const dds::ReaderCounters c = state.counters();
  std::printf("rt/lowstate: %u writer(s), %.0f Hz valid over %.1f s\n", state.matched_writers(),
              c.accepted / opt.duration_s, opt.duration_s);
  PrintCounters(c, state.matched_writers());
  if (c.received == 0) {
    ++problems;
    std::printf(
        "  FAIL no LowState on domain %u via %s (check the interface, the domain id: robot 0, "
        "unitree_mujoco 1, and that the robot is on)\n",
        participant.config().domain_id, participant.config().network_interface.c_str());
  } else if (c.crc_failures > 0) {
    ++problems;
    std::printf("  FAIL %llu LowState sample(s) with wrong CRC (a simulator without CRC? use --no-crc)\n",
                static_cast<unsigned long long>(c.crc_failures));
  } else if (c.accepted == 0) {
    ++problems;
    std::printf("  FAIL LowState arrives but no sample passes validation (NaN or |q| > 100 rad)\n");
  } else {
    std::printf("  ok\n");
  }

  const dds::ReaderCounters cmd = commands.counters();
  std::printf("rt/lowcmd: %u other writer(s)\n", commands.matched_writers());
  if (commands.matched_writers() > 0) {
    ++problems;
    std::printf(
        "  FAIL someone already writes rt/lowcmd (sport mode, another controller); crc_failures %llu\n",
        static_cast<unsigned long long>(cmd.crc_failures));
  }

  try {
    dds::MotionSwitcherClient switcher(participant);
    const dds::SportModeStatus mode = switcher.CheckMode(std::chrono::milliseconds(2000));
    if (mode.active()) {
      ++problems;
      std::printf("motion_switcher: sport mode ACTIVE: '%s' (form '%s'); the controller will release it\n",
                  mode.name.c_str(), mode.form.c_str());
    } else {
      std::printf("motion_switcher: no sport mode active\n");
    }
  } catch (const dds::DdsError& e) {
    std::printf("motion_switcher: %s (normal in simulation)\n", e.what());
  }
  std::printf(problems == 0 ? "check: OK\n" : "check: %d problem(s)\n", problems);
  return problems == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"burrow-dds: inspect the Go2 DDS link (rt/lowstate, rt/lowcmd, ...)"};
  Options opt;
  app.add_option("-d,--domain", opt.participant.domain_id,
                 "DDS domain id (robot 0, unitree_mujoco/burrow-sim 1)")
      ->capture_default_str();
  app.add_option("-n,--interface", opt.participant.network_interface,
                 "network interface name or IPv4 address")
      ->capture_default_str();
  app.add_flag("--no-crc", opt.no_crc, "accept LowState without a valid CRC (Python simulators send none)");
  app.require_subcommand(1);

  CLI::App* echo = app.add_subcommand("echo", "print the newest sample of a topic with rate and age");
  echo->add_option("topic", opt.topic,
                   "lowstate | lowcmd | wirelesscontroller | sportmodestate (rt/ optional)")
      ->required();
  echo->add_option("-c,--count", opt.count, "stop after this many prints (0: until Ctrl-C)");
  echo->add_option("-p,--period", opt.period_s, "seconds between prints")->capture_default_str();

  CLI::App* hz = app.add_subcommand("hz", "print the receive rate of a topic every period");
  hz->add_option("topic", opt.topic, "topic as for echo")->required();
  hz->add_option("-p,--period", opt.period_s, "seconds per measurement")->capture_default_str();

  CLI::App* list = app.add_subcommand("list", "list participants and topics seen on the domain");
  list->add_option("-t,--time", opt.duration_s, "seconds to listen")->capture_default_str();

  CLI::App* check =
      app.add_subcommand("check", "is the robot reachable, LowState valid, sport mode released?");
  check->add_option("-t,--time", opt.duration_s, "seconds to listen")->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    dds::Participant participant(opt.participant);
    if (echo->parsed()) return WithTopic<EchoFn>(participant, opt);
    if (hz->parsed()) return WithTopic<HzFn>(participant, opt);
    if (list->parsed()) return List(participant, opt);
    return Check(participant, opt);
  } catch (const dds::DdsError& e) {
    std::fprintf(stderr, "burrow-dds: %s\n", e.what());
    return 1;
  }
}
