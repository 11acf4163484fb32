// SPDX-License-Identifier: MIT
#include "io/sto.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <iterator>
#include <stdexcept>

namespace gyrogonio::io {

StoWriter::StoWriter(std::string name, std::vector<std::string> columns, bool in_degrees)
    : name_(std::move(name)), columns_(std::move(columns)), in_degrees_(in_degrees) {
  // A name with '=' would read as a key, one that says "endheader" would end the header early.
  if (name_.empty() || name_.find_first_of("\r\n=") != std::string::npos || name_.find("endheader") != std::string::npos) {
    throw std::invalid_argument("sto: the name '" + name_ + "' is empty or holds a line break, '=' or 'endheader'");
  }
  for (const auto& c : columns_) {
    const bool blank = std::any_of(c.begin(), c.end(), [](unsigned char ch) { return std::isspace(ch) != 0; });
    if (c.empty() || blank || c == "time") {
      throw std::invalid_argument("sto: column label '" + c + "' is empty, holds white space or repeats 'time'");
    }
  }
}

void StoWriter::row(double time_s, std::span<const double> values) {
  if (values.size() != columns_.size()) {
    throw std::invalid_argument(fmt::format("sto: a row of {} values for {} columns", values.size(), columns_.size()));
  }
  auto out = std::back_inserter(body_);
  fmt::format_to(out, "{}", time_s);
  for (double v : values) fmt::format_to(out, "\t{:.6f}", v);
  body_.push_back('\n');
  ++rows_;
}

std::string StoWriter::finish() const {
  std::string s = fmt::format("{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees={}\nendheader\ntime", name_, rows_,
                              columns_.size() + 1, in_degrees_ ? "yes" : "no");
  for (const auto& c : columns_) s += "\t" + c;
  s += "\n";
  s += body_;
  return s;
}

bool has_sto_extension(std::string_view path) {
  if (path.size() < 4) return false;
  std::string ext(path.substr(path.size() - 4));
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".sto" || ext == ".mot";
}

}  // namespace gyrogonio::io
