// SPDX-License-Identifier: MIT
#include "cli/tables.hpp"

#include <gyrogonio/eval/stats.hpp>
#include <gyrogonio/eval/summary.hpp>
#include <gyrogonio/method_table.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

namespace gyrogonio::cli {

void sort_results(std::vector<TrialResult>& results) {
  std::stable_sort(results.begin(), results.end(),
                   [](const TrialResult& a, const TrialResult& b) { return a.trial < b.trial; });
  for (std::size_t i = 1; i < results.size(); ++i) {
    if (results[i].trial == results[i - 1].trial) {
      throw Error{kInputData, fmt::format("trial '{}' appears twice in the results", results[i].trial)};
    }
  }
}

PAdjust parse_p_adjust(const std::string& s) {
  if (s == "none") return PAdjust::kNone;
  if (s == "holm") return PAdjust::kHolm;
  throw Error{kUsage, "--p-adjust '" + s + "': expected none or holm"};
}

Format parse_format(const std::string& s) {
  if (s == "text") return Format::kText;
  if (s == "markdown") return Format::kMarkdown;
  if (s == "csv") return Format::kCsv;
  if (s == "json") return Format::kJson;
  throw Error{kUsage, "--format '" + s + "': expected text, markdown, csv or json"};
}

namespace {

/// The reference filter the results were scored against (issue 12: the footnote named the default
/// even when --ref-cutoff-hz or --ref-order changed it).
std::string reference_note(const std::vector<TrialResult>& res) {
  const double hz = res.empty() ? 2.5 : res.front().ref_cutoff_hz;
  const int order = res.empty() ? 2 : res.front().ref_order;
  const char* suffix = order == 1 ? "st" : order == 2 ? "nd" : order == 3 ? "rd" : "th";
  const bool central = !res.empty() && res.front().central_velocity;
  return fmt::format("reference: goniometer, {}{}-order {} Hz Butterworth run forwards and backwards, velocity by {}",
                     order, suffix, hz, central ? "the central difference (--velocity-diff central)" : "eq. (10)");
}


bool any_finite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::string num(double v, int decimals = 2) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-"; }

std::string mean_sd_cell(const MeanSd& m, bool mark) {
  if (m.n == 0) return "-";
  std::string s = num(m.mean);
  if (m.n >= 2) s += " (" + num(m.sd) + ")";
  if (mark) s += " *";
  return s;
}

namespace {
/// The method table's row named `name` exactly, if any.
const MethodInfo* find_method(std::string_view name) {
  for (Method m : kEveryMethod) {
    if (method_name(m) == name) return &method_info(m);
  }
  return nullptr;
}
}  // namespace

std::string describe_method(const std::string& key) {
  const MethodInfo* i = find_method(key);
  if (i == nullptr || i->null_source.empty()) return "";
  return fmt::format("{} / {}", i->null_source, i->reset);
}

std::string row_label(const std::string& key) {
  const auto [base, c] = split_row_key(key);
  if (base == "gonio") return c == 0.0 ? "Gonio" : fmt::format("Gonio {} Hz", c);
  const MethodInfo* i = find_method(base);
  if (i == nullptr) return "Method " + key;
  if (c != 0.0) return fmt::format("{} {} Hz", i->label, c);
  return std::string(i->label);
}

std::string trial_label(const std::string& path) {
  auto s = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  const auto dot = s.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? s : s.substr(0, dot);
}

std::string alpha_note(double alpha, std::size_t n, PAdjust p_adjust) {
  return fmt::format("* differs from the lowest mean of its column in a paired t-test, p < {} (n = {} trial{}){}",
                     alpha, n, n == 1 ? "" : "s",
                     p_adjust == PAdjust::kHolm ? "; p Holm-adjusted over each column's comparisons" : "");
}

}  // namespace

std::vector<Table> summary_tables(const std::vector<TrialResult>& res, double alpha, PAdjust p_adjust) {
  std::vector<Table> tables;
  const auto keys = row_order(res);
  std::vector<std::string> method_keys;  // gyro methods + unfiltered accelerometer
  for (const auto& k : keys) {
    if (is_method_key(k) || k == "acc") method_keys.push_back(k);
  }
  bool truth = false;
  for (const auto& k : keys) truth = truth || any_finite(metric_column(res, k, 4));

  // Table 1/3/4 style: methods against the reference.
  {
    Table t;
    t.title = fmt::format("Knee angle and angular velocity, RMS difference from the reference: mean (SD) over {} trial{}",
                          res.size(), res.size() == 1 ? "" : "s");
    t.header = {"Method", "Null / reset", "Angle (deg)", "Velocity (deg/s)", "Angle, unfiltered ref", "Velocity, unfiltered ref"};
    std::vector<int> metrics = {0, 1, 2, 3};
    std::vector<std::string> rows = method_keys;
    if (truth) {
      t.header.push_back("Angle vs truth");
      t.header.push_back("Velocity vs truth");
      metrics.push_back(4);
      metrics.push_back(5);
      if (std::find(keys.begin(), keys.end(), "gonio") != keys.end()) rows.push_back("gonio");
    }
    std::vector<ColumnTests> marks;
    for (int k : metrics) marks.push_back(column_tests(res, k >= 4 ? rows : method_keys, k, p_adjust));
    for (const auto& key : rows) {
      std::vector<std::string> cells = {row_label(key), key == "acc" ? "accelerometer only" :
                                                        key == "gonio" ? "goniometer (unfiltered)" : describe_method(key)};
      for (std::size_t i = 0; i < metrics.size(); ++i) {
        const int k = metrics[i];
        if (key == "gonio" && k < 4) {
          cells.push_back("-");
          continue;
        }
        cells.push_back(mean_sd_cell(mean_sd(metric_column(res, key, k)), significant(marks[i], key, alpha)));
      }
      t.rows.push_back(std::move(cells));
    }
    t.notes.push_back(reference_note(res));
    t.notes.push_back(alpha_note(alpha, res.size(), p_adjust));
    if (!t.rows.empty()) tables.push_back(std::move(t));
  }

  // Table 2 style: accelerometer and goniometer at each cut-off.
  {
    std::vector<double> cut;
    for (const auto& k : keys) {
      const auto [base, c] = split_row_key(k);
      if ((base == "acc" || base == "gonio") && std::find(cut.begin(), cut.end(), c) == cut.end()) cut.push_back(c);
    }
    if (!cut.empty()) {
      Table t;
      t.title = "Accelerometer and goniometer, 2nd-order Butterworth (causal) at each cut-off: mean (SD)";
      t.header = {""};
      for (double c : cut) t.header.push_back(cutoff_label(c));
      struct Line { const char* label; const char* base; int k; };
      std::vector<Line> lines = {{"Accel angle (deg)", "acc", 0}, {"Gonio angle (deg)", "gonio", 0},
                                 {"Accel velocity (deg/s)", "acc", 1}, {"Gonio velocity (deg/s)", "gonio", 1}};
      if (truth) {
        lines.push_back({"Accel angle vs truth", "acc", 4});
        lines.push_back({"Gonio angle vs truth", "gonio", 4});
        lines.push_back({"Accel velocity vs truth", "acc", 5});
        lines.push_back({"Gonio velocity vs truth", "gonio", 5});
      }
      for (const auto& l : lines) {
        std::vector<std::string> cells = {l.label};
        bool any = false;
        for (double c : cut) {
          const auto key = row_key(l.base, c);
          const auto ms = mean_sd(metric_column(res, key, l.k));
          any = any || ms.n > 0;
          cells.push_back(mean_sd_cell(ms, false));
        }
        if (any) t.rows.push_back(std::move(cells));
      }
      t.notes.push_back("RMS difference from the processed reference (or from truth); unfiltered = no digital filter");
      tables.push_back(std::move(t));
    }
  }

  // Table 3 style: trial by trial.
  if (!method_keys.empty()) {
    Table t;
    t.title = "Per trial: RMS angle (deg) and velocity (deg/s) difference from the reference";
    t.header = {"Trial"};
    for (const auto& k : method_keys) t.header.push_back(k == "acc" ? "Accel angle" : k + " angle");
    for (const auto& k : method_keys) t.header.push_back(k == "acc" ? "Accel vel" : k + " vel");
    std::vector<std::vector<double>> cols;
    for (int k : {0, 1}) {
      for (const auto& key : method_keys) cols.push_back(metric_column(res, key, k));
    }
    for (std::size_t i = 0; i < res.size(); ++i) {
      std::vector<std::string> cells = {trial_label(res[i].trial)};
      for (const auto& c : cols) cells.push_back(num(c[i]));
      t.rows.push_back(std::move(cells));
    }
    std::vector<std::string> mean_row = {"Mean"}, sd_row = {"SD"};
    for (const auto& c : cols) {
      const auto ms = mean_sd(c);
      mean_row.push_back(num(ms.mean));
      sd_row.push_back(num(ms.sd));
    }
    t.rows.push_back(std::move(mean_row));
    t.rows.push_back(std::move(sd_row));
    tables.push_back(std::move(t));
  }

  // Paired t-tests between every pair of methods.
  if (method_keys.size() >= 2 && res.size() >= 2) {
    Table t;
    t.title = fmt::format("Paired t-tests between methods (alpha = {}): mean difference, t, p", alpha);
    t.header = {"Pair", "Angle diff", "t", "p", "", "Velocity diff", "t", "p", ""};
    const std::vector<TTest> tests[2] = {pairwise_ttests(res, method_keys, 0, p_adjust), pairwise_ttests(res, method_keys, 1, p_adjust)};
    std::size_t pair = 0;
    for (std::size_t a = 0; a < method_keys.size(); ++a) {
      for (std::size_t b = a + 1; b < method_keys.size(); ++b, ++pair) {
        std::vector<std::string> cells = {row_label(method_keys[a]) + " - " + row_label(method_keys[b])};
        for (int k : {0, 1}) {
          const TTest& tt = tests[k][pair];
          cells.push_back(num(tt.mean_diff));
          cells.push_back(num(tt.t));
          cells.push_back(std::isfinite(tt.p) ? fmt::format("{:.3g}", tt.p) : "-");
          cells.push_back(std::isfinite(tt.p) && tt.p < alpha ? "*" : "");
        }
        t.rows.push_back(std::move(cells));
      }
    }
    t.notes.push_back(fmt::format("* p < {}: the two methods' errors differ{}", alpha,
                                  p_adjust == PAdjust::kHolm
                                      ? fmt::format(" (p Holm-adjusted over the {} pairs of each metric)", pair)
                                      : ""));
    tables.push_back(std::move(t));
  }
  return tables;
}

std::string render_tables_text(const std::vector<Table>& tables) {
  std::string out;
  for (const auto& t : tables) {
    std::vector<std::size_t> w(t.header.size(), 0);
    auto width = [](const std::string& s) {
      std::size_t n = 0;
      for (unsigned char c : s) n += (c & 0xC0) != 0x80;  // UTF-8 code points
      return n;
    };
    for (std::size_t i = 0; i < t.header.size(); ++i) w[i] = width(t.header[i]);
    for (const auto& r : t.rows) {
      for (std::size_t i = 0; i < r.size() && i < w.size(); ++i) w[i] = std::max(w[i], width(r[i]));
    }
    out += t.title + "\n\n";
    auto line = [&](const std::vector<std::string>& cells) {
      std::string l;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::size_t pad = w[i] - std::min(w[i], width(cells[i]));
        if (i == 0) {
          l += cells[i] + std::string(pad, ' ');
        } else {
          l += "  " + std::string(pad, ' ') + cells[i];
        }
      }
      while (!l.empty() && l.back() == ' ') l.pop_back();
      out += "  " + l + "\n";
    };
    line(t.header);
    std::size_t total = 0;
    for (auto x : w) total += x + 2;
    out += "  " + std::string(total > 2 ? total - 2 : 0, '-') + "\n";
    for (const auto& r : t.rows) line(r);
    for (const auto& n : t.notes) out += "  " + n + "\n";
    out += "\n";
  }
  return out;
}

std::string render_tables_markdown(const std::vector<Table>& tables) {
  std::string out;
  auto esc = [](const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '|') o += '\\';
      if (c == '*') o += '\\';
      o += c;
    }
    return o;
  };
  for (const auto& t : tables) {
    out += "**";
    out += t.title;
    out += "**\n\n|";
    for (const auto& h : t.header) {
      out += ' ';
      out += esc(h);
      out += " |";
    }
    out += "\n|";
    for (std::size_t i = 0; i < t.header.size(); ++i) out += i == 0 ? "---|" : "---:|";
    out += "\n";
    for (const auto& r : t.rows) {
      out += "|";
      for (const auto& c : r) {
        out += ' ';
        out += esc(c);
        out += " |";
      }
      out += "\n";
    }
    out += "\n";
    for (const auto& n : t.notes) out += esc(n) + "  \n";
    out += "\n";
  }
  return out;
}

std::string html_escape(std::string_view s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string render_table_html(const Table& t) {
  std::string o = "<table>\n<caption>" + html_escape(t.title) + "</caption>\n<thead><tr>";
  for (const auto& h : t.header) o += "<th>" + html_escape(h) + "</th>";
  o += "</tr></thead>\n<tbody>\n";
  for (const auto& r : t.rows) {
    o += "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) o += (i == 0 ? "<th>" : "<td>") + html_escape(r[i]) + (i == 0 ? "</th>" : "</td>");
    o += "</tr>\n";
  }
  o += "</tbody>\n</table>\n";
  for (const auto& n : t.notes) o += "<p class=\"note\">" + html_escape(n) + "</p>\n";
  return o;
}

namespace {

std::string render_csv(const std::vector<TrialResult>& res, double alpha, PAdjust p_adjust) {
  std::string o = "scope,row,metric,value,sd,n,p_vs_best,significant\n";
  const auto keys = row_order(res);
  for (const auto& r : res) {
    for (const auto& row : r.rows) {
      for (int k = 0; k < kMetricCount; ++k) {
        const double v = metric(row, k);
        if (!std::isfinite(v)) continue;
        o += fmt::format("{},{},{},{},,1,,\n", io::csv_quote(r.trial), row.row, kMetricNames[k], fmt_double(v));
      }
    }
  }
  for (int k = 0; k < kMetricCount; ++k) {
    std::vector<std::string> group;
    for (const auto& key : keys) {
      if (is_method_key(key) || key == "acc") group.push_back(key);
    }
    const ColumnTests m = column_tests(res, group, k, p_adjust);
    for (const auto& key : keys) {
      const auto ms = mean_sd(metric_column(res, key, k));
      if (ms.n == 0) continue;
      const auto it = m.vs.find(key);
      const std::string p = it != m.vs.end() && std::isfinite(it->second.p) ? fmt_double(it->second.p) : "";
      o += fmt::format("mean,{},{},{},{},{},{},{}\n", key, kMetricNames[k], fmt_double(ms.mean),
                       std::isfinite(ms.sd) ? fmt_double(ms.sd) : "", ms.n, p, significant(m, key, alpha) ? 1 : 0);
    }
  }
  return o;
}

std::string render_json(const std::vector<TrialResult>& res, double alpha, PAdjust p_adjust) {
  std::string o = fmt::format("{{\n  \"alpha\": {},\n{}  \"trials\": [\n", json_number(alpha),
                              p_adjust == PAdjust::kHolm ? "  \"p_adjust\": \"holm\",\n" : "");
  for (std::size_t i = 0; i < res.size(); ++i) o += "    " + to_json_line(res[i]) + (i + 1 < res.size() ? ",\n" : "\n");
  o += "  ],\n  \"summary\": [\n";
  const auto keys = row_order(res);
  std::vector<std::string> group;
  for (const auto& key : keys) {
    if (is_method_key(key) || key == "acc") group.push_back(key);
  }
  bool first = true;
  for (const auto& key : keys) {
    std::string line = fmt::format("{{\"row\":{}", json_string(key));
    bool any = false;
    for (int k = 0; k < kMetricCount; ++k) {
      const auto ms = mean_sd(metric_column(res, key, k));
      if (ms.n == 0) continue;
      any = true;
      const ColumnTests m = column_tests(res, group, k, p_adjust);
      const auto it = m.vs.find(key);
      line += fmt::format(",\"{}\":{{\"mean\":{},\"sd\":{},\"n\":{},\"p_vs_best\":{},\"significant\":{}}}",
                          kMetricNames[k], json_number(ms.mean), json_number(ms.sd), ms.n,
                          it != m.vs.end() ? json_number(it->second.p) : "null",
                          significant(m, key, alpha) ? "true" : "false");
    }
    if (!any) continue;
    o += std::string(first ? "" : ",\n") + "    " + line + "}";
    first = false;
  }
  o += "\n  ],\n  \"ttests\": [\n";
  first = true;
  const std::vector<TTest> tests[2] = {pairwise_ttests(res, group, 0, p_adjust), pairwise_ttests(res, group, 1, p_adjust)};
  std::size_t pair = 0;
  for (std::size_t a = 0; a < group.size(); ++a) {
    for (std::size_t b = a + 1; b < group.size(); ++b, ++pair) {
      for (int k : {0, 1}) {
        const TTest& tt = tests[k][pair];
        o += std::string(first ? "" : ",\n") +
             fmt::format("    {{\"a\":{},\"b\":{},\"metric\":\"{}\",\"mean_diff\":{},\"t\":{},\"p\":{},\"df\":{},"
                         "\"significant\":{}}}",
                         json_string(group[a]), json_string(group[b]), kMetricNames[k], json_number(tt.mean_diff),
                         json_number(tt.t), json_number(tt.p), tt.df,
                         std::isfinite(tt.p) && tt.p < alpha ? "true" : "false");
        first = false;
      }
    }
  }
  o += "\n  ]\n}\n";
  return o;
}

}  // namespace

std::string render(const std::vector<TrialResult>& results, double alpha, Format f, PAdjust p_adjust) {
  switch (f) {
    case Format::kText: return render_tables_text(summary_tables(results, alpha, p_adjust));
    case Format::kMarkdown: return render_tables_markdown(summary_tables(results, alpha, p_adjust));
    case Format::kCsv: return render_csv(results, alpha, p_adjust);
    case Format::kJson: return render_json(results, alpha, p_adjust);
  }
  return {};
}

}  // namespace gyrogonio::cli
