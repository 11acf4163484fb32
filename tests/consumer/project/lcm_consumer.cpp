// SPDX-License-Identifier: MIT
// A controller-side program on the installed package alone: the library estimates a still 60° knee,
// the estimate goes out as gyrogonio_lcm::knee_t on memq:// and comes back decoded; a 6-axis raw sample
// (gyrogonio_lcm::raw_imu_t, what a rig publishes on <PREFIX>_RAW6_THIGH) encodes and decodes.
#include <gyrogonio/gyrogonio.hpp>
#include <gyrogonio_lcm/knee_t.hpp>
#include <gyrogonio_lcm/raw_cluster_t.hpp>
#include <gyrogonio_lcm/raw_imu_pair_t.hpp>
#include <gyrogonio_lcm/raw_imu_t.hpp>
#include <lcm/lcm.h>

#include <cstdio>
#include <vector>

namespace {
struct Received {
  std::vector<gyrogonio_lcm::knee_t> knees;
};
void on_knee(const lcm_recv_buf_t* rb, const char*, void* user) {
  gyrogonio_lcm::knee_t k;
  if (k.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) static_cast<Received*>(user)->knees.push_back(k);
}
}  // namespace

int main() {
  lcm_t* lcm = lcm_create("memq://");
  if (lcm == nullptr) return 2;
  Received got;
  lcm_subscribe(lcm, "GYROGONIO_KNEE", &on_knee, &got);
  gyrogonio::MethodF<double> knee(gyrogonio::KneeParams{}, 100.0);
  gyrogonio_lcm::knee_t msg{};
  std::vector<unsigned char> buf(static_cast<std::size_t>(msg.getEncodedSize()) + 64);
  for (int k = 0; k < 300; ++k) {
    const auto o = knee.update(k * 0.01, {1.0, 0.0, 0.4}, {0.5, -0.866025, -0.3});
    msg.utime = 1'700'000'000'000'000 + k * 10'000;
    msg.seq = k;
    msg.knee_deg = o.knee_deg;
    msg.knee_vel_dps = o.knee_vel_dps;
    msg.method = "F";
    msg.flags = o.flags;
    const int n = msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    if (n < 0 || lcm_publish(lcm, "GYROGONIO_KNEE", buf.data(), static_cast<unsigned>(n)) != 0) return 3;
    while (lcm_handle_timeout(lcm, 0) > 0) {
    }
  }
  lcm_destroy(lcm);
  if (got.knees.size() != 300) return 4;
  gyrogonio_lcm::raw_imu_t imu{};
  imu.utime = 1'700'000'000'000'000;
  imu.az_g = 0.98;
  imu.gx_dps = -12.5;
  imu.has_raw = true;
  imu.raw_counts[5] = 4096;
  std::vector<unsigned char> ib(static_cast<std::size_t>(imu.getEncodedSize()));
  gyrogonio_lcm::raw_imu_t back{};
  if (imu.encode(ib.data(), 0, static_cast<int>(ib.size())) < 0 ||
      back.decode(ib.data(), 0, static_cast<int>(ib.size())) < 0 || back.az_g != 0.98 || back.gx_dps != -12.5 ||
      back.raw_counts[5] != 4096)
    return 5;
  gyrogonio_lcm::raw_imu_pair_t pair{};
  pair.shank_gy_dps = 3.0;
  std::vector<unsigned char> pb(static_cast<std::size_t>(pair.getEncodedSize()));
  gyrogonio_lcm::raw_imu_pair_t pair_back{};
  if (pair.encode(pb.data(), 0, static_cast<int>(pb.size())) < 0 ||
      pair_back.decode(pb.data(), 0, static_cast<int>(pb.size())) < 0 || pair_back.shank_gy_dps != 3.0)
    return 6;
  std::printf("knee_t on memq: knee_deg=%.2f seq=%lld hash=%016llx\n", got.knees.back().knee_deg,
              static_cast<long long>(got.knees.back().seq),
              static_cast<unsigned long long>(gyrogonio_lcm::knee_t::getHash()));
  std::printf("raw_imu_t round trip: az_g=%.2f gx_dps=%.1f hash=%016llx\n", back.az_g, back.gx_dps,
              static_cast<unsigned long long>(gyrogonio_lcm::raw_imu_t::getHash()));
  return 0;
}
