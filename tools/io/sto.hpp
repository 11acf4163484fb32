// SPDX-License-Identifier: MIT
#pragma once
/// @file sto.hpp
/// OpenSim's storage time-series format (.sto, and .mot, whose data section is the same), version 1,
/// as OpenSim's documentation describes it ("Storage (.sto) Files"): a header of one name line,
/// `version=1`, `nRows=` (data rows), `nColumns=` (columns, time included), `inDegrees=yes|no`, and
/// `endheader`; then one line of tab-separated column labels, `time` first, and the rows, tab
/// separated, time increasing. The header comes first, so the writer holds the rows until finish().
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gyrogonio::io {

class StoWriter {
 public:
  /// `name`: the header's first line (no line breaks, no '='); `columns`: the labels after `time`
  /// (no tabs, no white space). std::invalid_argument when either breaks the format.
  StoWriter(std::string name, std::vector<std::string> columns, bool in_degrees = true);

  /// One row: `time_s` and exactly one value per column (std::invalid_argument otherwise), each
  /// printed with six decimals, time as the shortest decimal that reads back to it.
  void row(double time_s, std::span<const double> values);
  std::size_t rows() const noexcept { return rows_; }
  /// The whole file: header, labels and rows.
  std::string finish() const;

 private:
  std::string name_;
  std::vector<std::string> columns_;
  bool in_degrees_;
  std::string body_;
  std::size_t rows_{0};
};

/// True when `path` ends in .sto or .mot (either case): the extensions that imply the format.
bool has_sto_extension(std::string_view path);

}  // namespace gyrogonio::io
