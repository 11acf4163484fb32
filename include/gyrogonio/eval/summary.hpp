// SPDX-License-Identifier: MIT
#pragma once
/// @file eval/summary.hpp
/// The figures of the summary tables over many trials' results (Tables 1–4 of Williamson & Andrews
/// 2001): the rows in the paper's order, a row's metric trial by trial, the lowest mean of a column
/// and every other row's paired t-test against it, and the pairwise t-tests between rows, with the
/// p-values optionally Holm-adjusted. Numbers only: the tools turn them into text.
#include "gyrogonio/eval/stats.hpp"
#include "gyrogonio/eval/trial.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace gyrogonio {

/// How the p-values of a family of paired t-tests are adjusted before they are compared with alpha:
/// not at all (the paper's), or by Holm's step-down method (holm_adjust).
enum class PAdjust { kNone, kHolm };

/// A method's row ("A".."Z", "robust"), as opposed to the accelerometer's and goniometer's.
inline bool is_method_key(std::string_view k) noexcept {
  return (k.size() == 1 && k[0] >= 'A' && k[0] <= 'Z') || k == "robust";
}

/// Every row key of the results in the paper's order: methods A–F, the accelerometer (unfiltered,
/// then by falling cut-off), the goniometer likewise, anything else between the methods and the
/// accelerometer; independent of which trial came first.
inline std::vector<std::string> row_order(std::span<const TrialResult> results) {
  std::vector<std::string> keys;
  for (const auto& r : results) {
    for (const auto& row : r.rows) {
      if (std::find(keys.begin(), keys.end(), row.row) == keys.end()) keys.push_back(row.row);
    }
  }
  auto rank = [](const std::string& k) {
    const auto [base, c] = split_row_key(k);
    const int group = base.size() == 1 && base[0] >= 'A' && base[0] <= 'Z' ? 0 : base == "acc" ? 2 : base == "gonio" ? 3 : 1;
    return std::tuple<int, double, std::string>(group, c == 0.0 ? -INFINITY : -c, k);
  };
  std::sort(keys.begin(), keys.end(), [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  return keys;
}

/// Row `key`'s metric k (kMetricNames) trial by trial, NaN where a trial lacks it.
inline std::vector<double> metric_column(std::span<const TrialResult> results, std::string_view key, int k) {
  std::vector<double> v;
  v.reserve(results.size());
  for (const auto& r : results) {
    double x = NAN;
    for (const auto& row : r.rows) {
      if (row.row == key) x = metric(row, k);
    }
    v.push_back(x);
  }
  return v;
}

/// One column of a summary table: the row with the lowest mean and each other row's paired t-test
/// against it (trial by trial).
struct ColumnTests {
  std::string best;                 ///< the key with the lowest mean; empty when no row has a value
  std::map<std::string, TTest> vs;  ///< key → paired_ttest(its column, best's column)
};

/// ColumnTests of metric k over `keys`; with PAdjust::kHolm the comparisons with the best are one family.
inline ColumnTests column_tests(std::span<const TrialResult> res, std::span<const std::string> keys, int k,
                                PAdjust p_adjust = PAdjust::kNone) {
  ColumnTests m;
  double best = INFINITY;
  for (const auto& key : keys) {
    const auto ms = mean_sd(metric_column(res, key, k));
    if (ms.n > 0 && ms.mean < best) {
      best = ms.mean;
      m.best = key;
    }
  }
  if (m.best.empty()) return m;
  const auto b = metric_column(res, m.best, k);
  for (const auto& key : keys) {
    if (key == m.best) continue;
    m.vs[key] = paired_ttest(metric_column(res, key, k), b);
  }
  if (p_adjust == PAdjust::kHolm) {
    std::vector<double> p;
    for (const auto& [key, tt] : m.vs) p.push_back(tt.p);
    const auto q = holm_adjust(p);
    std::size_t i = 0;
    for (auto& [key, tt] : m.vs) tt.p = q[i++];
  }
  return m;
}

/// Whether `key` differs from its column's best at level alpha.
inline bool significant(const ColumnTests& m, std::string_view key, double alpha) {
  const auto it = m.vs.find(std::string(key));
  return it != m.vs.end() && std::isfinite(it->second.p) && it->second.p < alpha;
}

/// The paired t-tests of every pair of `keys` on metric k, in the order (keys[a], keys[b]) for a < b
/// (a's column minus b's); with PAdjust::kHolm the pairs are one family.
inline std::vector<TTest> pairwise_ttests(std::span<const TrialResult> res, std::span<const std::string> keys, int k,
                                          PAdjust p_adjust = PAdjust::kNone) {
  std::vector<TTest> out;
  for (std::size_t a = 0; a < keys.size(); ++a) {
    for (std::size_t b = a + 1; b < keys.size(); ++b) {
      out.push_back(paired_ttest(metric_column(res, keys[a], k), metric_column(res, keys[b], k)));
    }
  }
  if (p_adjust == PAdjust::kHolm) {
    std::vector<double> p;
    for (const auto& t : out) p.push_back(t.p);
    const auto q = holm_adjust(p);
    for (std::size_t i = 0; i < out.size(); ++i) out[i].p = q[i];
  }
  return out;
}

}  // namespace gyrogonio
