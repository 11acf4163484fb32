// SPDX-License-Identifier: MIT
// Offline equals live (issue 17, item 4): a session recorded off a live memq:// bus as lcm-logger
// records it (every raw message with its host receive time), with a publisher restart after a
// silence longer than --timeout-s and undecodable messages on the raw channels, gives through
// `gyrogonio estimate session.lcmlog` the KNEE messages the live bridge published, sample for sample.
// The same for a 6-axis session (raw_imu_t on RAW6_*, the 6-axis knee with its hinge axes found online).
#include "bridge/lcm_bridge.hpp"
#include "bridge/lcm_url.hpp"

#include <gyrogonio/methods.hpp>
#include <gyrogonio/six_axis_stepper.hpp>
#include <gyrogonio_lcm/knee2_t.hpp>
#include <gyrogonio_lcm/raw_imu_t.hpp>
#include <lcm/eventlog.h>

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::bridge;
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000;  // a whole second, µs
constexpr std::int64_t kPeriod = 10'000;             // 100 Hz

/// A leg still for 1 s, then swinging, with gyro offsets on both clusters.
std::pair<ClusterSample<double>, ClusterSample<double>> motion(std::int64_t k) {
  const double t = static_cast<double>(k) / 100.0;
  const double moving = t > 1.0 ? 1.0 : 0.0;
  const double w = 2.0 * M_PI * 0.8;
  const double th = 10.0 + moving * 20.0 * std::sin(w * (t - 1.0));
  const double sh = th + 30.0 + moving * 25.0 * std::sin(w * (t - 1.0) - 0.7);
  const double dth = moving * 20.0 * w * std::cos(w * (t - 1.0));
  const double dsh = dth + moving * 25.0 * w * std::cos(w * (t - 1.0) - 0.7);
  auto cl = [](double tilt_deg, double rate_dps, double offset) {
    const double r = tilt_deg * M_PI / 180.0;
    return ClusterSample<double>{std::cos(r), -std::sin(r), rate_dps + offset};
  };
  return {cl(th, dth, 0.7), cl(sh, dsh, -0.4)};
}

/// What lcm-logger does: every message on the subscribed channels, stamped with its receive time.
struct Logger {
  lcm_eventlog_t* log;
  std::int64_t n{0};
  std::map<std::pair<std::string, std::int64_t>, std::int64_t> recv;  ///< (channel, utime) -> receive time
  static void on(const lcm_recv_buf_t* rb, const char* channel, void* u) {
    auto* self = static_cast<Logger*>(u);
    lcm_eventlog_event_t e{};
    e.eventnum = self->n++;
    e.timestamp = rb->recv_utime;
    e.channellen = static_cast<std::int32_t>(std::char_traits<char>::length(channel));
    e.datalen = static_cast<std::int32_t>(rb->data_size);
    e.channel = const_cast<char*>(channel);
    e.data = rb->data;
    lcm_eventlog_write_event(self->log, &e);
    gyrogonio_lcm::raw_cluster_t m;
    if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) self->recv[{channel, m.utime}] = rb->recv_utime;
  }
};

/// Subscribes `channel`, each message that decodes as a T appended to `out` (queue of 100 000).
template <class T>
void collect(lcm_t* lcm, const std::string& channel, std::vector<T>& out) {
  auto* sub = lcm_subscribe(
      lcm, channel.c_str(),
      [](const lcm_recv_buf_t* rb, const char*, void* u) {
        T m;
        if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) static_cast<std::vector<T>*>(u)->push_back(m);
      },
      &out);
  lcm_subscription_set_queue_capacity(sub, 100000);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  return f;
}

}  // namespace

TEST_CASE("estimate on a recorded session equals the live bridge, restart and malformed messages included",
          "[lcm][offline-live]") {
  const fs::path dir = fs::path(GYROGONIO_BINARY_DIR) / "offline-live";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path log_path = dir / "session.lcmlog";
  const Channels ch = Channels::from_prefix("OFFLIVE");

  std::vector<gyrogonio_lcm::knee_t> knees;
  std::vector<gyrogonio_lcm::knee2_t> knees2;
  std::map<std::pair<std::string, std::int64_t>, std::int64_t> recv;
  std::vector<gyrogonio_lcm::knee_event_t> events;
  std::vector<std::pair<std::int64_t, std::int64_t>> published;  // (k, seq) of each raw pair
  std::int64_t malformed_live = 0;
  {
    LcmHandle bus("memq://");
    Logger logger{lcm_eventlog_create(log_path.c_str(), "w"), 0, {}};
    REQUIRE(logger.log != nullptr);
    auto* ls = lcm_subscribe(bus.get(), "OFFLIVE_RAW.*", &Logger::on, &logger);
    lcm_subscription_set_queue_capacity(ls, 100000);
    collect(bus.get(), ch.knee, knees);
    collect(bus.get(), ch.knee2, knees2);
    collect(bus.get(), ch.event, events);
    // The bridge's defaults (timeout 0.5 s of host time), as `estimate` assumes them.
    LcmBridge<AnyKneeEstimator<double>> bridge(bus.get(), bus.get(), ch, "F",
                                               AnyKneeEstimator<double>(Method::F, KneeParams{}, 100.0),
                                               BridgeParams{}, ClockMode::kWall);
    auto drain = [&] {
      while (bridge.step(0) > 0) {
      }
    };
    auto publish = [&](const std::string& channel, const std::vector<std::uint8_t>& b) {
      REQUIRE(lcm_publish(bus.get(), channel.c_str(), b.data(), static_cast<unsigned>(b.size())) == 0);
      drain();
    };
    auto cluster_msg = [](std::int64_t k, std::int64_t seq, const ClusterSample<double>& s) {
      gyrogonio_lcm::raw_cluster_t m{};
      m.utime = kT0 + k * kPeriod;
      m.seq = seq;
      m.ax_g = s.ax_g;
      m.ay_g = s.ay_g;
      m.gz_dps = s.gz_dps;
      std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
      m.encode(b.data(), 0, static_cast<int>(b.size()));
      return b;
    };
    auto pair = [&](std::int64_t k, std::int64_t seq) {
      const auto [th, sh] = motion(k);
      publish(ch.raw_thigh, cluster_msg(k, seq, th));
      publish(ch.raw_shank, cluster_msg(k, seq, sh));
      published.emplace_back(k, seq);
    };
    for (std::int64_t k = 0; k < 300; ++k) {
      pair(k, 1000 + k);
      if (k == 150) publish(ch.raw_thigh, {0xde, 0xad, 0xbe, 0xef, 0x01});  // garbage on a raw channel
    }
    {
      gyrogonio_lcm::raw_pair_t wrong{};  // the wrong type on a cluster channel
      std::vector<std::uint8_t> b(static_cast<std::size_t>(wrong.getEncodedSize()));
      wrong.encode(b.data(), 0, static_cast<int>(b.size()));
      publish(ch.raw_shank, b);
    }
    // The publisher stops for 0.8 s of host time (> the 0.5 s timeout) and restarts its counter.
    const std::int64_t until = wall_utime_us() + 800'000;
    while (wall_utime_us() < until) bridge.step(20);
    for (std::int64_t k = 380; k < 700; ++k) {
      pair(k, k - 380);
      if (k == 500) publish(ch.raw_thigh, {0x00, 0x01});
    }
    drain();
    malformed_live = bridge.counters().malformed;
    lcm_unsubscribe(bus.get(), ls);
    recv = logger.recv;
    lcm_eventlog_destroy(logger.log);
  }
  int reinits = 0;
  for (const auto& e : events) reinits += e.type == gyrogonio_lcm::knee_event_t::REINIT;
  REQUIRE(reinits == 1);
  REQUIRE(malformed_live == 3);
  REQUIRE(knees.size() == published.size());

  const fs::path out = dir / "offline.csv", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + GYROGONIO_EXE + "' estimate '" + log_path.string() +
                          "' -m F --sample-rate-hz 100 -o '" + out.string() + "' 2> '" + err.string() + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream es(err);
  const std::string warnings((std::istreambuf_iterator<char>(es)), std::istreambuf_iterator<char>());
  INFO(warnings);
  CHECK(warnings.find("3 raw message(s) did not decode") != std::string::npos);
  CHECK(warnings.find("1 publisher restart(s)") != std::string::npos);

  std::ifstream in(out);
  std::string line;
  REQUIRE(std::getline(in, line));
  REQUIRE(line.starts_with("t_s,knee_deg,knee_vel_dps,thigh_tilt_deg,shank_tilt_deg"));
  const std::int64_t origin = knees.front().utime - knees.front().utime % 1'000'000;
  std::size_t i = 0, restart_row = 0;
  double worst = 0.0;
  while (std::getline(in, line)) {
    REQUIRE(i < knees.size());
    const auto f = split(line);
    REQUIRE(f.size() == 10);
    const auto& k = knees[i];
    CHECK(std::abs(std::stod(f[0]) - static_cast<double>(k.utime - origin) / 1e6) < 1e-9);
    const double live[8] = {k.knee_deg, k.knee_vel_dps, k.thigh_tilt_deg, k.shank_tilt_deg,
                            k.thigh_rate_dps, k.shank_rate_dps, k.thigh_null_dps, k.shank_null_dps};
    for (int c = 0; c < 8; ++c) worst = std::max(worst, std::abs(std::stod(f[static_cast<std::size_t>(c) + 1]) - live[c]));
    CHECK(std::stoll(f[9]) == k.flags);
    if (k.utime == kT0 + 380 * kPeriod) restart_row = i;
    ++i;
  }
  CHECK(i == knees.size());
  // Every value as `estimate` prints it (6 decimals) from the same double.
  CHECK(worst <= 5e-7);
  // The restart matters here: the live bridge re-initialised (initialising again at the restart), and
  // the library run straight through, as `estimate` treated the restart before, differs by degrees.
  REQUIRE(restart_row == 300);
  CHECK((knees[restart_row].flags & kInitialising) != 0);
  AnyKneeEstimator<double> straight(Method::F, KneeParams{}, 100.0);
  double differs = 0.0;
  for (std::size_t j = 0; j < published.size(); ++j) {
    const auto [th, sh] = motion(published[j].first);
    const auto o = straight.update(static_cast<double>(published[j].first * kPeriod) / 1e6, th, sh);
    differs = std::max(differs, std::abs(o.knee_deg - knees[j].knee_deg));
  }
  CHECK(differs > 1.0);

  // KNEE2 (issue 17, item 6): beside every KNEE, with the host receive times of its raw pair (the
  // ones lcm-logger recorded) and a publish time not before them.
  REQUIRE(knees2.size() == knees.size());
  for (std::size_t j = 0; j < knees.size(); ++j) {
    const auto& a = knees[j];
    const auto& b = knees2[j];
    CHECK(b.seq == a.seq);
    CHECK(b.utime == a.utime);
    CHECK(b.knee_deg == a.knee_deg);
    CHECK(b.flags == a.flags);
    CHECK(b.thigh_recv_utime == recv.at({ch.raw_thigh, a.utime}));
    CHECK(b.shank_recv_utime == recv.at({ch.raw_shank, a.utime}));
    CHECK(b.publish_utime >= std::max(b.thigh_recv_utime, b.shank_recv_utime));
  }
  fs::remove_all(dir);
}

namespace {

/// Rotation matrices (row-major) and their use on vectors.
using Mat3 = std::array<std::array<double, 3>, 3>;
Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}
Mat3 rot(int axis, double deg) {
  const double r = deg * M_PI / 180.0, c = std::cos(r), s = std::sin(r);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  Mat3 m{};
  m[axis][axis] = 1.0;
  m[i][i] = c;
  m[i][j] = -s;
  m[j][i] = s;
  m[j][j] = c;
  return m;
}
/// Mᵀ v: a world vector in the axes of a board whose orientation (board -> world) is M.
std::array<double, 3> in_board(const Mat3& m, const std::array<double, 3>& v) {
  return {m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2], m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
          m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2]};
}

/// The leg of motion() read by two 6-axis boards mounted at arbitrary orientations on their segments
/// (world: x up, z lateral; a segment at tilt θ is Rz(θ)), with a gyro offset on each board's axes.
std::pair<ImuSample<double>, ImuSample<double>> motion6(std::int64_t k) {
  static const Mat3 mount_t = mul(rot(0, 35.0), mul(rot(1, -20.0), rot(2, 50.0)));
  static const Mat3 mount_s = mul(rot(0, -60.0), mul(rot(1, 15.0), rot(2, -110.0)));
  const auto [th, sh] = motion(k);
  auto board = [](const ClusterSample<double>& planar, const Mat3& mount, const std::array<double, 3>& offset) {
    const double tilt = std::atan2(-planar.ay_g, planar.ax_g) * 180.0 / M_PI;
    const Mat3 m = mul(rot(2, tilt), mount);
    const auto f = in_board(m, {1.0, 0.0, 0.0});                    // still: +1 g up
    const auto w = in_board(m, {0.0, 0.0, planar.gz_dps});          // rotation about the lateral hinge
    return ImuSample<double>{f[0], f[1], f[2], w[0] + offset[0], w[1] + offset[1], w[2] + offset[2]};
  };
  // motion()'s own gyro offsets (0.7, -0.4 deg/s about the hinge) come along in planar.gz_dps.
  return {board(th, mount_t, {0.3, -0.2, 0.1}), board(sh, mount_s, {-0.1, 0.25, 0.2})};
}

}  // namespace

TEST_CASE("6-axis: estimate on a recorded raw_imu_t session equals the live bridge, restart and malformed messages "
          "included", "[lcm][offline-live][six-axis]") {
  const fs::path dir = fs::path(GYROGONIO_BINARY_DIR) / "offline-live6";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path log_path = dir / "session.lcmlog";
  const Channels ch = Channels::from_prefix("OFFLIVE6");

  std::vector<gyrogonio_lcm::knee_t> knees;
  std::vector<gyrogonio_lcm::knee_event_t> events;
  std::vector<std::int64_t> published;  // k of each raw pair
  std::int64_t malformed_live = 0;
  {
    LcmHandle bus("memq://");
    Logger logger{lcm_eventlog_create(log_path.c_str(), "w"), 0, {}};
    REQUIRE(logger.log != nullptr);
    auto* ls = lcm_subscribe(bus.get(), "OFFLIVE6_RAW.*", &Logger::on, &logger);
    lcm_subscription_set_queue_capacity(ls, 100000);
    collect(bus.get(), ch.knee, knees);
    collect(bus.get(), ch.event, events);
    // -m robust on a 6-axis stream with the options' defaults: the hinge axes identified online, as
    // `estimate --hinge-online` identifies them.
    LcmBridge<SixAxisStepper, ImuSample<double>> bridge(bus.get(), bus.get(), ch, "robust",
                                                             SixAxisStepper(SixAxisKneeParams{}, 100.0),
                                                             BridgeParams{}, ClockMode::kWall);
    auto drain = [&] {
      while (bridge.step(0) > 0) {
      }
    };
    auto publish = [&](const std::string& channel, const std::vector<std::uint8_t>& b) {
      REQUIRE(lcm_publish(bus.get(), channel.c_str(), b.data(), static_cast<unsigned>(b.size())) == 0);
      drain();
    };
    auto encode = [](const auto& m) {
      std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
      m.encode(b.data(), 0, static_cast<int>(b.size()));
      return b;
    };
    auto imu_msg = [&](std::int64_t k, std::int64_t seq, const ImuSample<double>& s) {
      gyrogonio_lcm::raw_imu_t m{};
      m.utime = kT0 + k * kPeriod;
      m.seq = seq;
      m.ax_g = s.ax_g;
      m.ay_g = s.ay_g;
      m.az_g = s.az_g;
      m.gx_dps = s.gx_dps;
      m.gy_dps = s.gy_dps;
      m.gz_dps = s.gz_dps;
      return encode(m);
    };
    auto pair = [&](std::int64_t k, std::int64_t seq) {
      const auto [th, sh] = motion6(k);
      publish(ch.raw6_thigh, imu_msg(k, seq, th));
      publish(ch.raw6_shank, imu_msg(k, seq, sh));
      published.push_back(k);
    };
    // Long enough for the online hinge identification (200 informative samples, every 4th kept) to find
    // the axes before the restart and again after it.
    for (std::int64_t k = 0; k < 1200; ++k) {
      pair(k, 1000 + k);
      if (k == 150) publish(ch.raw6_thigh, {0xde, 0xad, 0xbe, 0xef, 0x01});  // garbage on a raw channel
      if (k == 200) {
        // Planar messages of the same prefix: not this bridge's channels (and skipped by the loader).
        gyrogonio_lcm::raw_cluster_t planar{};
        planar.utime = kT0 + k * kPeriod;
        publish(ch.raw_thigh, encode(planar));
        publish(ch.raw_shank, encode(planar));
      }
    }
    publish(ch.raw6_shank, encode(gyrogonio_lcm::raw_cluster_t{}));  // the wrong type on a 6-axis channel
    // The publisher stops for 0.8 s of host time (> the 0.5 s timeout) and restarts its counter.
    const std::int64_t until = wall_utime_us() + 800'000;
    while (wall_utime_us() < until) bridge.step(20);
    for (std::int64_t k = 1280; k < 2600; ++k) {
      pair(k, k - 1280);
      if (k == 1500) publish(ch.raw6_thigh, {0x00, 0x01});
    }
    drain();
    malformed_live = bridge.counters().malformed;
    lcm_unsubscribe(bus.get(), ls);
    lcm_eventlog_destroy(logger.log);
  }
  int reinits = 0;
  for (const auto& e : events) reinits += e.type == gyrogonio_lcm::knee_event_t::REINIT;
  REQUIRE(reinits == 1);
  REQUIRE(malformed_live == 3);
  REQUIRE(knees.size() == published.size());
  CHECK(knees.front().method == "robust");

  const fs::path out = dir / "offline.csv", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + GYROGONIO_EXE + "' estimate '" + log_path.string() +
                          "' -m robust --hinge-online --sample-rate-hz 100 -o '" + out.string() + "' 2> '" +
                          err.string() + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream es(err);
  const std::string warnings((std::istreambuf_iterator<char>(es)), std::istreambuf_iterator<char>());
  INFO(warnings);
  CHECK(warnings.find("6-axis input: -m robust runs the 6-axis knee") != std::string::npos);
  CHECK(warnings.find("3 raw message(s) did not decode") != std::string::npos);
  CHECK(warnings.find("2 message(s) on the planar raw channels skipped") != std::string::npos);
  CHECK(warnings.find("1 publisher restart(s)") != std::string::npos);

  std::ifstream in(out);
  std::string line;
  REQUIRE(std::getline(in, line));
  REQUIRE(line.starts_with("t_s,knee_deg,knee_vel_dps,thigh_tilt_deg,shank_tilt_deg"));
  const std::int64_t origin = knees.front().utime - knees.front().utime % 1'000'000;
  std::size_t i = 0, restart_row = 0;
  double worst = 0.0;
  while (std::getline(in, line)) {
    REQUIRE(i < knees.size());
    const auto f = split(line);
    REQUIRE(f.size() == 10);
    const auto& k = knees[i];
    CHECK(std::abs(std::stod(f[0]) - static_cast<double>(k.utime - origin) / 1e6) < 1e-9);
    const double live[8] = {k.knee_deg, k.knee_vel_dps, k.thigh_tilt_deg, k.shank_tilt_deg,
                            k.thigh_rate_dps, k.shank_rate_dps, k.thigh_null_dps, k.shank_null_dps};
    for (int c = 0; c < 8; ++c) worst = std::max(worst, std::abs(std::stod(f[static_cast<std::size_t>(c) + 1]) - live[c]));
    CHECK(std::stoll(f[9]) == k.flags);
    if (k.utime == kT0 + 1280 * kPeriod) restart_row = i;
    ++i;
  }
  CHECK(i == knees.size());
  CHECK(worst <= 5e-7);  // every value as `estimate` prints it (6 decimals) from the same double
  std::printf("6-axis offline vs live: %zu estimates, max |offline - live| %.3g\n", i, worst);
  REQUIRE(restart_row == 1200);
  // The hinge axes were found online before the restart (kUncertain clears), lost at the REINIT (the knee
  // starts again as at the first sample) and found again.
  constexpr std::int64_t uncertain = kUncertain | (kUncertain << kShankShift);
  CHECK((knees[restart_row - 1].flags & uncertain) == 0);
  CHECK((knees[restart_row].flags & uncertain) == uncertain);
  CHECK((knees.back().flags & uncertain) == 0);
  // The restart matters: the knee run straight through (no REINIT) differs from the live bridge's.
  SixAxisStepper straight(SixAxisKneeParams{}, 100.0);
  double differs = 0.0;
  for (std::size_t j = 0; j < published.size(); ++j) {
    const auto [th, sh] = motion6(published[j]);
    const auto o = straight.update(static_cast<double>(published[j] * kPeriod) / 1e6, th, sh);
    differs = std::max(differs, std::abs(o.knee_deg - knees[j].knee_deg));
  }
  std::printf("6-axis straight through (no restart) vs live: max |knee difference| %.3g deg\n", differs);
  CHECK(differs > 1e-3);
  fs::remove_all(dir);
}
