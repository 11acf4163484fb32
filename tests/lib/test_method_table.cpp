// SPDX-License-Identifier: MIT
// The method table (method_table.hpp) and the policy concepts (concepts.hpp): everything derived from
// the table agrees with it, and a policy written outside the library plugs into the scalar and the
// batch path with no edit of the library.
#include "support.hpp"

#include "gyrogonio/batch.hpp"
#include "gyrogonio/concepts.hpp"
#include "gyrogonio/methods.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cctype>
#include <cmath>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

using namespace gyrogonio;

static_assert(std::is_same_v<MethodA<double>, KneeEstimator<double, PreviousDayNuller, NoResetter>>);
static_assert(std::is_same_v<MethodB<float>, KneeEstimator<float, StartOfTrialNuller, NoResetter>>);
static_assert(std::is_same_v<MethodC<double>, KneeEstimator<double, AutoNuller, NoResetter>>);
static_assert(std::is_same_v<MethodD<double>, KneeEstimator<double, PreviousDayNuller, AutoResetter>>);
static_assert(std::is_same_v<MethodE<double>, KneeEstimator<double, StartOfTrialNuller, AutoResetter>>);
static_assert(std::is_same_v<MethodF<float>, KneeEstimator<float, AutoNuller, AutoResetter>>);
static_assert(LaneNuller<PreviousDayNuller> && LaneNuller<StartOfTrialNuller> && LaneNuller<AutoNuller>);
static_assert(LaneResetter<NoResetter> && LaneResetter<AutoResetter>);
static_assert(SegmentTiltEstimator<SegmentEstimator<float, AutoNuller, AutoResetter>>);
static_assert(SegmentTiltEstimator<AccelOnlySegmentEstimator<double>>);
static_assert(SegmentTiltEstimator<RobustSegmentEstimator<double>>);
static_assert(!Nuller<NoResetter> && !Resetter<AutoNuller>);
static_assert(std::variant_size_v<AnyKneeEstimator<double>::Variant> == kEveryMethod.size());

TEST_CASE("the method table names every method once and everything derived from it agrees", "[methods]") {
  std::set<std::string> names, labels;
  for (std::size_t i = 0; i < kEveryMethod.size(); ++i) {
    const Method m = kEveryMethod[i];
    const MethodInfo& info = method_info(m);
    CHECK(info.method == m);
    CHECK(names.insert(std::string(info.name)).second);
    CHECK(labels.insert(std::string(info.label)).second);
    CHECK(parse_method(info.name) == m);
    std::string upper(info.name);
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    CHECK(parse_method(upper) == m);
    AnyKneeEstimator<double> e(m, {}, 100.0);
    CHECK(e.method() == m);
    CHECK(e.variant().index() == i);  // the variant's alternatives are the table's rows in order
  }
  CHECK(method_choices() == "A, B, C, D, E, F, acc, robust");
  CHECK(method_choices("|", true) == "A|B|C|D|E|F|acc");
  CHECK(kAllMethods.size() == 7);
  for (Method m : {Method::A, Method::B, Method::C, Method::D, Method::E, Method::F}) CHECK(batch_lanes_support(m));
  CHECK_FALSE(batch_lanes_support(Method::Acc));
  CHECK_FALSE(batch_lanes_support(Method::Robust));
  CHECK(method_info(Method::C).null_source == "auto");
  CHECK(method_info(Method::D).reset == "auto");
  REQUIRE_THROWS_WITH(parse_method("G"),
                      Catch::Matchers::ContainsSubstring("expected one of A, B, C, D, E, F, acc, robust"));
}

namespace {

/// A policy of our own: the null is the median of the last three gyro values seen at a check,
/// never at rest, a nonsense rule that exists only to differ from every shipped policy.
class MedianOfThreeNuller {
 public:
  MedianOfThreeNuller(const SegmentParams&, const SegmentCoefficients&) {}
  double initial_null(double start_mean_dps) const noexcept { return start_mean_dps; }
  void push(double, double gyro_dps, bool, bool gyro_ok) noexcept {
    if (!gyro_ok) return;
    g_[0] = g_[1];
    g_[1] = g_[2];
    g_[2] = gyro_dps;
    ++n_;
  }
  void invalidate() noexcept { n_ = 0; }
  bool check(double& null_dps) noexcept {
    if (n_ < 3) return false;
    null_dps = median(g_[0], g_[1], g_[2]);
    return true;
  }
  void reset() noexcept { n_ = 0; }
  /// What changes, so an estimator using this policy can be saved and continue (concepts.hpp).
  struct State {
    double g[3]{};
    long n{0};
  };
  State get_state() const { return {{g_[0], g_[1], g_[2]}, n_}; }
  void set_state(const State& s) noexcept {
    for (int i = 0; i < 3; ++i) g_[i] = s.g[i];
    n_ = s.n;
  }

  template <std::size_t W>
  class Lanes {
   public:
    using LaneD = typename detail::batch::LaneTypes<W>::LaneD;
    using LaneI = typename detail::batch::LaneTypes<W>::LaneI;
    using LaneIElem = typename detail::batch::LaneTypes<W>::LaneIElem;
    Lanes(const SegmentParams&, const SegmentCoefficients&) {}
    static void initial_null(const LaneD& start_mean_dps, const LaneD&, LaneD& null_dps) noexcept {
      null_dps = start_mean_dps;
    }
    void push(const LaneD&, const LaneD& gyro_dps) noexcept {
      g_[0] = g_[1];
      g_[1] = g_[2];
      g_[2] = gyro_dps;
      ++n_;
    }
    void check(LaneD& null_dps, LaneI& flags) noexcept {
      if (n_ < 3) return;
      for (std::size_t l = 0; l < W; ++l) null_dps[l] = median(g_[0][l], g_[1][l], g_[2][l]);
      flags |= static_cast<LaneIElem>(kNullUpdated);
    }
    void reset() noexcept { n_ = 0; }

   private:
    LaneD g_[3]{};
    long n_{0};
  };

 private:
  static double median(double a, double b, double c) noexcept {
    return std::max(std::min(a, b), std::min(std::max(a, b), c));
  }
  double g_[3]{};
  long n_{0};
};

}  // namespace

static_assert(LaneNuller<MedianOfThreeNuller>);

TEST_CASE("a policy written outside the library runs on the scalar and the batch path alike", "[methods][batch]") {
  const double rate = 100.0;
  KneeParams p;
  std::vector<std::vector<double>> t(kBatchLanes);
  std::vector<std::vector<ClusterSample<double>>> th(kBatchLanes), sh(kBatchLanes);
  for (std::size_t l = 0; l < kBatchLanes; ++l) {
    for (int k = 0; k < 700 + 37 * static_cast<int>(l); ++k) {
      const double s = k / rate, a = 0.6 * std::sin(1.3 * s + static_cast<double>(l)), b = a + 0.4 * std::sin(2.1 * s);
      t[l].push_back(s);
      th[l].push_back({std::cos(a), -std::sin(a), 0.3 + 74.5 * std::cos(1.3 * s + static_cast<double>(l)) * 0.6});
      sh[l].push_back({std::cos(b), -std::sin(b), -0.2 + 74.5 * std::cos(1.3 * s + static_cast<double>(l)) * 0.6 +
                                                      0.4 * 2.1 * kDegPerRad * std::cos(2.1 * s)});
    }
  }
  std::vector<BatchTrial<double>> trials;
  std::vector<std::vector<double>> knee(kBatchLanes);
  std::vector<std::vector<std::uint32_t>> flags(kBatchLanes);
  std::vector<BatchOutput<double>> outs;
  for (std::size_t l = 0; l < kBatchLanes; ++l) {
    trials.push_back({t[l], th[l], sh[l]});
    knee[l].resize(t[l].size());
    flags[l].resize(t[l].size());
  }
  for (std::size_t l = 0; l < kBatchLanes; ++l) outs.push_back({knee[l], {}, flags[l], {}, {}});
  std::vector<const BatchTrial<double>*> tp;
  std::vector<const BatchOutput<double>*> op;
  for (std::size_t l = 0; l < kBatchLanes; ++l) {
    tp.push_back(&trials[l]);
    op.push_back(&outs[l]);
  }
  std::vector<std::size_t> dirty;
  detail::batch::run_lanes<double, MedianOfThreeNuller, AutoResetter>(
      p, rate, std::span<const BatchTrial<double>* const>(tp), std::span<const BatchOutput<double>* const>(op), dirty);
  CHECK(dirty.empty());
  std::size_t nulls = 0;
  for (std::size_t l = 0; l < kBatchLanes; ++l) {
    KneeEstimator<double, MedianOfThreeNuller, AutoResetter> scalar(p, rate);
    for (std::size_t k = 0; k < t[l].size(); ++k) {
      const auto o = scalar.update(t[l][k], th[l][k], sh[l][k]);
      REQUIRE(std::abs(o.knee_deg - knee[l][k]) <= kBatchToleranceDeg);
      REQUIRE(o.flags == flags[l][k]);
      nulls += (o.flags & kNullUpdated) ? 1 : 0;
    }
  }
  CHECK(nulls > 100);  // the policy really ran
}
