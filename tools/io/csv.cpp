// SPDX-License-Identifier: MIT
#include "io/csv.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <charconv>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace gyrogonio::io {

void throw_io_error(const std::string& what, const std::string& path) {
  const int e = errno;
  throw IoError(what + " '" + path + "': " + (e != 0 ? std::strerror(e) : "unknown error"));
}

namespace {
constexpr std::size_t kMaxLineBytes = std::size_t{64} << 20;

std::string fmt_expected_after_quote(char d) { return std::string("expected '") + d + "' after a quoted field"; }

/// One 16-byte block of a row: bit i of each mask stands for byte i.
struct Block {
  unsigned delim;  ///< the delimiter
  unsigned end;    ///< a line end: LF, or CR (CRLF, or a CR the general path reports)
  unsigned other;  ///< what only the general splitter handles: a quote, a blank around a field
};

/// `blank` is tab when tab is not the delimiter, else a second quote (so it adds nothing).
inline Block scan_block(const char* p, char delim, char blank) noexcept {
#if defined(__SSE2__)
  const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const auto eq = [c](char x) { return _mm_cmpeq_epi8(c, _mm_set1_epi8(x)); };
  const auto bits = [](__m128i m) { return static_cast<unsigned>(_mm_movemask_epi8(m)); };
  return {bits(eq(delim)), bits(_mm_or_si128(eq('\n'), eq('\r'))),
          bits(_mm_or_si128(_mm_or_si128(eq('"'), eq(' ')), eq(blank)))};
#else
  Block b{0, 0, 0};
  for (unsigned i = 0; i < 16; ++i) {
    const char c = p[i];
    b.delim |= unsigned{c == delim} << i;
    b.end |= unsigned{c == '\n' || c == '\r'} << i;
    b.other |= unsigned{c == '"' || c == ' ' || c == blank} << i;
  }
  return b;
#endif
}

bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char c = a[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != b[i]) return false;
  }
  return true;
}
}  // namespace

bool parse_double(std::string_view f, double& out) noexcept {
  if (f.empty()) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* b = f.data();
  const char* e = b + f.size();
  bool neg = false;
  if (*b == '+' || *b == '-') {
    neg = *b == '-';
    ++b;
    if (b == e || *b == '+' || *b == '-') return false;
  }
  // Fast path (Clinger): no exponent, an integer mantissa m <= 2^53 (exactly a double) and at most
  // 22 decimals (10^d exactly a double): m / 10^d is one correctly rounded operation, so the same
  // double as from_chars. At most 19 digits, so that m cannot wrap.
  {
    static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                        1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    const char* p = b;
    std::uint64_t m = 0;
    unsigned d = 0;
    while (p != e && (d = static_cast<unsigned char>(*p) - unsigned{'0'}) < 10) {
      m = m * 10 + d;
      ++p;
    }
    const auto int_digits = p - b;
    std::ptrdiff_t decimals = 0;
    if (p != e && *p == '.') {
      const char* q = ++p;
      while (p != e && (d = static_cast<unsigned char>(*p) - unsigned{'0'}) < 10) {
        m = m * 10 + d;
        ++p;
      }
      decimals = p - q;
    }
    if (p == e && int_digits + decimals > 0 && int_digits + decimals <= 19 && decimals <= 22 &&
        m <= (std::uint64_t{1} << 53)) {
      const double v = static_cast<double>(m) / kPow10[decimals];
      out = neg ? -v : v;
      return true;
    }
  }
  // from_chars accepts "nan(...)" and "inf"; say what we accept ourselves.
  const std::string_view body(b, static_cast<std::size_t>(e - b));
  if (iequals(body, "nan")) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (iequals(body, "inf") || iequals(body, "infinity")) {
    out = neg ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    return true;
  }
  if (!((*b >= '0' && *b <= '9') || *b == '.')) return false;
  double v = 0.0;
  const auto r = std::from_chars(b, e, v, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow is ±inf; an underflow to 0 or a denormal is a legitimate tiny value.
    // from_chars leaves v unspecified here, so decide from the exponent sign.
    const char* p = std::find_if(b, e, [](char c) { return c == 'e' || c == 'E'; });
    const bool tiny = p != e && p + 1 != e && p[1] == '-';
    v = tiny ? 0.0 : std::numeric_limits<double>::infinity();
  } else if (r.ec != std::errc{} || r.ptr != e) {
    return false;
  }
  out = neg ? -v : v;
  return true;
}

std::string csv_quote(std::string_view f) {
  if (f.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(f);
  std::string s = "\"";
  for (char c : f) {
    if (c == '"') s += '"';
    s += c;
  }
  s += '"';
  return s;
}

namespace {
/// True when the regular file `path` starts with gzip's magic bytes 1f 8b.
bool is_gzip_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  unsigned char m[2] = {0, 0};
  const bool gz = std::fread(m, 1, 2, f) == 2 && m[0] == 0x1f && m[1] == 0x8b;
  std::fclose(f);
  return gz;
}
}  // namespace

Delimiter parse_delimiter(std::string_view s) {
  if (s == "auto") return Delimiter::kAuto;
  if (s == "," || s == "comma") return Delimiter::kComma;
  if (s == ";" || s == "semicolon") return Delimiter::kSemicolon;
  if (s == "tab" || s == "\\t" || s == "\t") return Delimiter::kTab;
  throw std::invalid_argument("--delimiter '" + std::string(s) + "': expected auto, ',', ';' or tab");
}

char delimiter_char(Delimiter d) noexcept {
  switch (d) {
    case Delimiter::kComma: return ',';
    case Delimiter::kSemicolon: return ';';
    case Delimiter::kTab: return '\t';
    case Delimiter::kAuto: break;
  }
  return 0;
}

CsvReader::CsvReader(std::string path, std::size_t buffer_bytes) : CsvReader(std::move(path), CsvOptions{}, buffer_bytes) {}

CsvReader::CsvReader(std::string path, const CsvOptions& opts, std::size_t buffer_bytes)
    : path_(std::move(path)), opts_(opts) {
  if (path_ == "-") {
    // zlib reads plain data through unchanged, so standard input may be compressed or not.
    const int fd = ::dup(0);
    gz_ = fd >= 0 ? ::gzdopen(fd, "rb") : nullptr;
    if (gz_ == nullptr) {
      if (fd >= 0) ::close(fd);
      file_ = stdin;
    } else {
      owns_file_ = true;
    }
  } else if (is_gzip_file(path_)) {
    errno = 0;
    gz_ = ::gzopen(path_.c_str(), "rb");
    if (gz_ == nullptr) throw_io_error("cannot open", path_);
    owns_file_ = true;
  } else {
    errno = 0;
    file_ = std::fopen(path_.c_str(), "rb");
    if (file_ == nullptr) throw_io_error("cannot open", path_);
    owns_file_ = true;
  }
  if (gz_ != nullptr) ::gzbuffer(static_cast<gzFile>(gz_), 1 << 17);
  // The destructor does not run when the constructor throws: close the file here then.
  try {
    read_header(buffer_bytes);
  } catch (...) {
    if (gz_ != nullptr) ::gzclose(static_cast<gzFile>(gz_));
    else if (owns_file_) std::fclose(file_);
    file_ = nullptr;
    gz_ = nullptr;
    throw;
  }
}

std::size_t CsvReader::read_some(char* dst, std::size_t n) {
  if (gz_ == nullptr) {
    // read(2), not fread: from a pipe, what has arrived is returned at once (fread would wait
    // for a full buffer), so `sensor | gyrogonio estimate -` streams.
    for (;;) {
      errno = 0;
      const ssize_t r = ::read(::fileno(file_), dst, n);
      if (r >= 0) return static_cast<std::size_t>(r);
      if (errno != EINTR) throw_io_error("cannot read", path_);
    }
  }
  auto* gz = static_cast<gzFile>(gz_);
  const unsigned want = static_cast<unsigned>(std::min<std::size_t>(n, 1u << 30));
  errno = 0;
  const int r = ::gzread(gz, dst, want);
  int err = Z_OK;
  const char* msg = ::gzerror(gz, &err);
  if (r < 0 || (r == 0 && err != Z_OK)) {
    if (err == Z_ERRNO) throw_io_error("cannot read", path_);
    ++line_;
    fail(1, err == Z_BUF_ERROR ? "the gzip stream ends early: the .gz file is truncated"
                               : std::string("corrupt gzip data: ") + (msg != nullptr ? msg : "unknown error"));
  }
  return static_cast<std::size_t>(r);
}

void CsvReader::read_header(std::size_t buffer_bytes) {
  buf_.resize(std::max<std::size_t>(buffer_bytes, 4096));
  std::string_view line;
  // The header is the first non-blank line.
  do {
    if (!read_line(line)) {
      fail(1, line_ == 0 ? "empty file: expected a header row (t_s,thigh_ax_g,...)"
                         : "no header row: the file has only blank lines");
    }
  } while (line.find_first_not_of(" \t") == std::string_view::npos);
  if (line_ == 1 && line.size() >= 3 && std::memcmp(line.data(), "\xEF\xBB\xBF", 3) == 0) {
    line.remove_prefix(3);  // UTF-8 BOM
  }
  delim_ = delimiter_char(opts_.delimiter);
  if (delim_ == 0) {
    // The separator of the header line: the most frequent of , ; tab outside quotes.
    std::size_t n[3] = {0, 0, 0};
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') quoted = !quoted;
      else if (!quoted) n[0] += c == ',', n[1] += c == ';', n[2] += c == '\t';
    }
    delim_ = n[1] > n[0] && n[1] >= n[2] ? ';' : (n[2] > n[0] && n[2] > n[1] ? '\t' : ',');
  }
  std::vector<std::string_view> fields;
  split(line, fields, true);
  header_.reserve(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].empty()) fail(column(i), "empty column name in the header");
    header_.emplace_back(fields[i]);
  }
  if (opts_.units_row != UnitsRow::kNone) detect_units_row();
}

void CsvReader::detect_units_row() {
  std::string_view line;
  for (;;) {
    if (!read_line(line)) return;  // no data rows: the caller says so
    if (line.find_first_not_of(" \t") != std::string_view::npos) break;
  }
  bool units = opts_.units_row == UnitsRow::kSkip;
  if (!units) {
    // A units row has text in some cell and a number in none; a data row has at least one number.
    std::vector<std::string_view> fields;
    const auto saved_rows = rows_;
    try {
      split(line, fields, false);
    } catch (const InputError&) {
      fields.clear();  // ragged: not a units row; next() reports it as a data row
    }
    rows_ = saved_rows;
    bool any_text = false, any_number = false;
    for (const auto f : fields) {
      if (f.empty()) continue;
      double v = 0;
      if (parse_double(f, v)) any_number = true;
      else any_text = true;
    }
    units = any_text && !any_number;
  }
  if (units) {
    units_line_ = line_;
    units_text_ = std::string(line.substr(0, 200));
    return;
  }
  pending_.assign(line.data(), line.size());
  has_pending_ = true;
}

CsvReader::~CsvReader() {
  if (gz_ != nullptr) ::gzclose(static_cast<gzFile>(gz_));
  else if (owns_file_ && file_ != nullptr) std::fclose(file_);
}

int CsvReader::find_column(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

void CsvReader::fail(std::size_t col, const std::string& message) const {
  throw InputError(path_, std::max<std::size_t>(line_, 1), col, message);
}

bool CsvReader::read_line(std::string_view& out) {
  if (!read_raw_line(out)) return false;
  check_no_cr(out);
  return true;
}

bool CsvReader::read_raw_line(std::string_view& out) {
  for (;;) {
    const char* start = buf_.data() + begin_;
    const void* nl = std::memchr(start, '\n', end_ - begin_);
    if (nl != nullptr) {
      const auto len = static_cast<std::size_t>(static_cast<const char*>(nl) - start);
      out = std::string_view(start, len);
      begin_ += len + 1;
      ++line_;
      if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
      return true;
    }
    if (eof_) {
      if (begin_ == end_) return false;
      out = std::string_view(start, end_ - begin_);  // last line without a newline
      begin_ = end_;
      ++line_;
      if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
      return true;
    }
    // Move the partial line to the front, grow if one line fills the buffer, and read more.
    if (begin_ > 0) {
      std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (end_ == buf_.size()) {
      // A buffer full of text without a line feed but with carriage returns: CR-only line ends.
      if (const void* cr = std::memchr(buf_.data(), '\r', end_ > 0 ? end_ - 1 : 0)) {
        ++line_;
        check_no_cr(std::string_view(buf_.data(), static_cast<std::size_t>(static_cast<const char*>(cr) - buf_.data()) + 2));
      }
      if (buf_.size() >= kMaxLineBytes) {
        ++line_;
        fail(1, "line longer than 64 MiB: is this a CSV file?");
      }
      buf_.resize(buf_.size() * 2);
    }
    const std::size_t n = read_some(buf_.data() + end_, buf_.size() - end_);
    end_ += n;
    if (n == 0) eof_ = true;
  }
}

void CsvReader::check_no_cr(std::string_view line) const {
  const auto cr = line.find('\r');
  if (cr == std::string_view::npos) return;
  if (cr + 1 < line.size() && line[cr + 1] == '\0') return;  // UTF-16 text: the header check says what it is
  throw InputError(path_, line_, cr + 1,
                   "a carriage return inside a line: the file has CR-only (classic Mac) line ends; convert them to "
                   "line feeds (tr '\\r' '\\n')");
}

void CsvReader::split(std::string_view line, std::vector<std::string_view>& fields, bool is_header) {
  fields.clear();
  starts_.clear();
  unquoted_.clear();
  row_length_ = line.size();
  std::size_t pos = 0;
  const std::size_t n = line.size();
  const std::size_t expected = is_header ? 0 : header_.size();
  const char d = delim_;
  for (;;) {
    std::size_t s = pos;
    while (s < n && (line[s] == ' ' || (line[s] == '\t' && d != '\t'))) ++s;
    if (s < n && line[s] == '"') {
      // Quoted field: up to the closing quote, "" is a quote.
      std::string value;
      std::size_t q = s + 1;
      bool closed = false;
      while (q < n) {
        if (line[q] == '"') {
          if (q + 1 < n && line[q + 1] == '"') {
            value += '"';
            q += 2;
            continue;
          }
          closed = true;
          ++q;
          break;
        }
        value += line[q++];
      }
      if (!closed) fail(s + 1, "unterminated quoted field (quoted line breaks are not supported)");
      while (q < n && (line[q] == ' ' || (line[q] == '\t' && d != '\t'))) ++q;
      if (q < n && line[q] != d) {
        fail(q + 1, d == '\t' ? std::string("expected a tab after a quoted field")
                              : fmt_expected_after_quote(d));
      }
      unquoted_.push_back(std::move(value));
      starts_.push_back(s);
      fields.emplace_back();  // patched below once unquoted_ stops reallocating
      pos = q;
    } else {
      // Fields are short (a number): a plain scan beats a memchr call per field.
      std::size_t e = s;
      while (e < n && line[e] != d) ++e;
      std::size_t t = e;
      while (t > s && (line[t - 1] == ' ' || (line[t - 1] == '\t' && d != '\t'))) --t;
      starts_.push_back(s);
      fields.emplace_back(line.data() + s, t - s);
      pos = e;
    }
    if (pos >= n) break;
    ++pos;  // the delimiter
    if (is_header && fields.size() >= kMaxColumns) {
      fail(pos, "more than " + std::to_string(kMaxColumns) + " columns in the header: is this a trial?");
    }
    if (expected != 0 && fields.size() >= expected) {
      fail(pos, "ragged row: more than the header's " + std::to_string(expected) + " fields");
    }
  }
  if (!unquoted_.empty()) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].data() == nullptr) fields[i] = unquoted_[k++];
    }
  }
  if (!is_header && fields.size() != expected) {
    fail(end_column(), "ragged row: " + std::to_string(fields.size()) + " field(s), the header has " +
                           std::to_string(expected));
  }
}

bool CsvReader::next_plain(std::vector<std::string_view>& fields) {
  // Only rows that end inside the buffer's whole blocks; the rest (the last bytes before a refill,
  // the file's last line) go through read_line.
  const std::size_t expected = header_.size();
  const char* const p = buf_.data() + begin_;
  const std::size_t avail = end_ - begin_;
  const char blank = delim_ == '\t' ? '"' : '\t';
  if (fields.size() != expected) fields.resize(expected);
  if (starts_.size() != expected) starts_.resize(expected);
  std::size_t k = 0, s = 0;  // fields found, start of the current one
  for (std::size_t base = 0; base + 16 <= avail; base += 16) {
    const Block b = scan_block(p + base, delim_, blank);
    const unsigned before = b.end != 0 ? (1u << __builtin_ctz(b.end)) - 1 : 0xFFFFu;
    if ((b.other & before) != 0) return false;
    for (unsigned dm = b.delim & before; dm != 0; dm &= dm - 1) {
      if (k + 1 >= expected) return false;  // ragged: the general path says so
      const std::size_t e = base + static_cast<unsigned>(__builtin_ctz(dm));
      starts_[k] = s;
      fields[k] = std::string_view(p + s, e - s);
      ++k;
      s = e + 1;
    }
    if (b.end == 0) continue;
    const std::size_t len = base + static_cast<unsigned>(__builtin_ctz(b.end));
    std::size_t used = len + 1;
    if (p[len] == '\r') {
      if (len + 1 >= avail || p[len + 1] != '\n') return false;
      used = len + 2;
    }
    if (len == 0 || k + 1 != expected) return false;  // a blank line, or too few fields
    starts_[k] = s;
    fields[k] = std::string_view(p + s, len - s);
    row_length_ = len;
    begin_ += used;
    ++line_;
    return true;
  }
  return false;
}

bool CsvReader::next(std::vector<std::string_view>& fields) {
  std::string_view line;
  if (has_pending_) {
    // The row detect_units_row() read ahead; line_ still counts it.
    has_pending_ = false;
    split(pending_, fields, false);
    ++rows_;
    return true;
  }
  if (opts_.fast_rows && next_plain(fields)) {
    ++rows_;
    return true;
  }
  for (;;) {
    if (!read_raw_line(line)) return false;
    if (line.find_first_not_of(" \t") != std::string_view::npos) break;
  }
  // Blank lines hold no carriage return, so checking here is checking every line, as read_line does.
  check_no_cr(line);
  split(line, fields, false);
  ++rows_;
  return true;
}

}  // namespace gyrogonio::io
