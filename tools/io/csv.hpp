// SPDX-License-Identifier: MIT
#pragma once
/// @file csv.hpp
/// A streaming CSV reader: fixed-size buffer (memory stays flat however long the file), one header
/// row, comma-separated fields (or `;` or tab: CsvOptions, detected from the header line on request),
/// hand-written splitting and std::from_chars number parsing.
///
/// Plain rows (no quote, no blank around a field, LF or CRLF end, the header's field count) are
/// split by a 16-byte SSE2 scan that finds the line end and the delimiters together; any other row
/// goes to the general splitter, which gives every message, so the errors are the same either way.
///
/// Accepted and handled silently: a UTF-8 byte-order mark, CRLF or LF line ends, a missing final
/// newline, blank lines (skipped), spaces or tabs around fields, double-quoted fields without
/// embedded newlines ("" is a literal quote), and gzip compression (recognised by its magic bytes,
/// whatever the name: `trial.csv.gz`, or `-` from a pipe). Everything else malformed is an
/// InputError with file:line:column: CR-only line ends, more than kMaxColumns columns, a line over
/// 64 MiB, a truncated or corrupt gzip stream.
#include "io/errors.hpp"

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gyrogonio::io {

/// More columns than any trial has; a header with more is not a trial (and would cost memory).
inline constexpr std::size_t kMaxColumns = 100000;

/// What separates the fields. kAuto takes the one of `,` `;` tab that occurs most often in the
/// header line outside quotes (`,` on a tie or when none occurs).
enum class Delimiter { kAuto, kComma, kSemicolon, kTab };
/// "auto" | "," | ";" | "tab" (also "comma", "semicolon", "\t"); std::invalid_argument otherwise.
Delimiter parse_delimiter(std::string_view s);
char delimiter_char(Delimiter d) noexcept;  ///< ',' ';' '\t'; 0 for kAuto

/// A row of units right under the header (`s;m/s^2;rad/s`, as lab software writes them).
/// kNone: there is none (the row is data); kAuto: skipped when no cell of that row is a number and
/// at least one is not empty (a data row always has a number); kSkip: that row is skipped whatever it holds.
enum class UnitsRow { kNone, kAuto, kSkip };

struct CsvOptions {
  Delimiter delimiter{Delimiter::kComma};
  UnitsRow units_row{UnitsRow::kNone};
  /// The SIMD scan of plain rows; false sends every row through the general splitter (the tests
  /// compare the two).
  bool fast_rows{true};
};

class CsvReader {
 public:
  /// Opens `path` ("-" is standard input) and reads the header row. Throws IoError when the file
  /// cannot be opened and InputError when it is empty or the header is malformed.
  explicit CsvReader(std::string path, std::size_t buffer_bytes = std::size_t{1} << 20);
  CsvReader(std::string path, const CsvOptions& opts, std::size_t buffer_bytes = std::size_t{1} << 20);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  const std::string& path() const noexcept { return path_; }
  const std::vector<std::string>& header() const noexcept { return header_; }
  /// Index of the header column named `name`, or -1.
  int find_column(std::string_view name) const noexcept;

  /// Reads the next non-blank row into `fields` (views valid until the next call). Returns false at
  /// the end of the file. A row whose field count differs from the header's is an InputError.
  bool next(std::vector<std::string_view>& fields);

  /// Line number (1-based) of the row last returned by next().
  std::size_t line() const noexcept { return line_; }
  /// 1-based byte column of field `i` of the row last returned by next().
  std::size_t column(std::size_t i) const noexcept { return i < starts_.size() ? starts_[i] + 1 : 1; }
  /// Column just past the end of the row last returned (for "missing field" messages).
  std::size_t end_column() const noexcept { return row_length_ + 1; }
  /// Number of data rows returned so far.
  std::size_t rows() const noexcept { return rows_; }
  /// The field separator in use (after detection).
  char delimiter() const noexcept { return delim_; }
  /// Line number of the units row that was skipped, 0 when none was; its text (at most 200 bytes).
  std::size_t units_row_line() const noexcept { return units_line_; }
  const std::string& units_row_text() const noexcept { return units_text_; }

  [[noreturn]] void fail(std::size_t column, const std::string& message) const;

 private:
  bool read_line(std::string_view& out);
  bool read_raw_line(std::string_view& out);  ///< read_line without the carriage-return check
  bool next_plain(std::vector<std::string_view>& fields);  ///< the fast path of next()
  void split(std::string_view line, std::vector<std::string_view>& fields, bool is_header);
  void check_no_cr(std::string_view line) const;
  void open();
  void detect_units_row();

  std::string path_;
  CsvOptions opts_;
  char delim_{','};
  std::size_t units_line_{0};
  std::string units_text_;
  std::string pending_;       ///< a row read ahead by detect_units_row() that turned out to be data
  bool has_pending_{false};
  void read_header(std::size_t buffer_bytes);  ///< the constructor's work after opening the file
  std::size_t read_some(char* dst, std::size_t n);  ///< from the file or the gzip stream
  std::FILE* file_{nullptr};
  void* gz_{nullptr};  ///< gzFile when the input is gzip-compressed
  bool owns_file_{false};
  std::vector<char> buf_;
  std::size_t begin_{0}, end_{0};
  bool eof_{false};
  std::size_t line_{0};
  std::size_t rows_{0};
  std::size_t row_length_{0};
  std::vector<std::size_t> starts_;
  std::vector<std::string> header_;
  std::vector<std::string> unquoted_;  // storage for fields that needed "" unescaping
};

/// Parses a whole field as a double: surrounding blanks were already trimmed; accepts a leading
/// '+', "nan", "inf", "infinity" (any case). An empty field is NaN (a missing value). Returns
/// false when the field is not a number.
bool parse_double(std::string_view field, double& out) noexcept;

/// Quotes a CSV field when it contains a comma, quote or line break.
std::string csv_quote(std::string_view field);

}  // namespace gyrogonio::io
