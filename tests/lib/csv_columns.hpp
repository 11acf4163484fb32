// SPDX-License-Identifier: MIT
#pragma once
// Test support: the named columns of a CSV, read without the tools' reader (tests/lib tests the
// library alone). Cells are split at commas and trimmed of spaces, quotes and a CR; a cell that is
// not a number in full becomes NaN, so the broken files of the corpora still drive the estimators
// through their invalid-input paths. A UTF-8 byte-order mark before the header is skipped.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace gyrogonio::test {

/// One vector per name of `names`, in that order, one value per data row; nullopt when the file has no
/// header or lacks one of the columns.
inline std::optional<std::vector<std::vector<double>>> read_columns(const std::filesystem::path& path,
                                                                    const std::vector<std::string>& names) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ' || cell.back() == '"')) cell.pop_back();
      while (!cell.empty() && (cell.front() == ' ' || cell.front() == '"')) cell.erase(0, 1);
      out.push_back(cell);
    }
    return out;
  };
  const std::vector<std::string> head = split(line);
  std::vector<std::size_t> col(names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    col[j] = head.size();
    for (std::size_t i = 0; i < head.size(); ++i) {
      if (head[i] == names[j]) col[j] = i;
    }
    if (col[j] == head.size()) return std::nullopt;
  }
  std::vector<std::vector<double>> out(names.size());
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    for (std::size_t j = 0; j < names.size(); ++j) {
      double v = std::numeric_limits<double>::quiet_NaN();
      if (col[j] < cells.size() && !cells[col[j]].empty()) {
        char* end = nullptr;
        const double x = std::strtod(cells[col[j]].c_str(), &end);
        if (end && *end == '\0') v = x;
      }
      out[j].push_back(v);
    }
  }
  return out;
}

/// The seven sensor columns of a canonical knee trial (docs/conventions.md), in their order.
inline const std::vector<std::string>& sensor_columns() {
  static const std::vector<std::string> names{"t_s",        "thigh_ax_g", "thigh_ay_g",  "thigh_gz_dps",
                                              "shank_ax_g", "shank_ay_g", "shank_gz_dps"};
  return names;
}

}  // namespace gyrogonio::test
