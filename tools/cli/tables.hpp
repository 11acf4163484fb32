#pragma once
/// @file tables.hpp
/// The paper-style summary of many trials' results (Tables 1–4 of Williamson & Andrews 2001):
/// mean (SD) across trials, paired t-tests at α marked in the tables, and the renderers
/// text | markdown | csv | json | html. `eval` and `summarize` both print through here, so the
/// same results give the same bytes.
#include "cli/results.hpp"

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

std::vector<Table> summary_tables(const std::vector<TrialResult>& results, double alpha);

enum class Format { kText, kMarkdown, kCsv, kJson };
Format parse_format(const std::string& s);

/// The whole summary in one format.
std::string render(const std::vector<TrialResult>& results, double alpha, Format f);
std::string render_tables_text(const std::vector<Table>& tables);
std::string render_tables_markdown(const std::vector<Table>& tables);
std::string render_table_html(const Table& t);
std::string html_escape(std::string_view s);

}  // namespace gyrogonio::cli
