// SPDX-License-Identifier: MIT
#pragma once
/// @file tables.hpp
/// The paper-style summary of many trials' results (Tables 1–4 of Williamson & Andrews 2001) as
/// text: the figures (mean (SD) across trials, paired t-tests) come from the library
/// (eval/summary.hpp); here they are laid out and marked at α, and rendered as
/// text | markdown | csv | json | html. `eval` and `summarize` both print through here, so the
/// same results give the same bytes.
#include "cli/results.hpp"

#include <gyrogonio/eval/summary.hpp>

#include <string>
#include <vector>

namespace gyrogonio::cli {

struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;
};

/// Sorts by trial path and rejects duplicates (Error{kInputData}).
void sort_results(std::vector<TrialResult>& results);

/// --p-adjust (the library's PAdjust, eval/summary.hpp): the family is a column's comparisons with
/// its lowest mean, and a metric's pairwise comparisons.
PAdjust parse_p_adjust(const std::string& s);  ///< "none" | "holm"; Error{kUsage} otherwise

std::vector<Table> summary_tables(const std::vector<TrialResult>& results, double alpha,
                                  PAdjust p_adjust = PAdjust::kNone);

enum class Format { kText, kMarkdown, kCsv, kJson };
Format parse_format(const std::string& s);

/// The whole summary in one format.
std::string render(const std::vector<TrialResult>& results, double alpha, Format f, PAdjust p_adjust = PAdjust::kNone);
std::string render_tables_text(const std::vector<Table>& tables);
std::string render_tables_markdown(const std::vector<Table>& tables);
std::string render_table_html(const Table& t);
std::string html_escape(std::string_view s);

}  // namespace gyrogonio::cli
