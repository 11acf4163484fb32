// SPDX-License-Identifier: MIT
// The reader's fast paths against independent truths (issue 18): parse_double's exact decimal path
// against strtod on random and edge-case strings, and CsvReader's SIMD row splitter against the
// general splitter (CsvOptions::fast_rows = false) and against the fields a hostile file was made of.
#include "cli_support.hpp"

#include "io/csv.hpp"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

using namespace gyrogonio;
using clitest::TempDir;
using clitest::write_file;

namespace {

/// The same double bit for bit (a NaN is not compared by value; -0 is not +0).
bool same_bits(double a, double b) {
  std::uint64_t x, y;
  std::memcpy(&x, &a, 8);
  std::memcpy(&y, &b, 8);
  return x == y;
}

/// strtod's reading of a string parse_double accepts (glibc's strtod rounds correctly); nullopt when
/// strtod does not take the whole string.
std::optional<double> strtod_whole(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

std::string digits(std::mt19937_64& rng, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += static_cast<char>('0' + rng() % 10);
  return s;
}

}  // namespace

TEST_CASE("parse_double gives strtod's double for every decimal, on the fast path and off it", "[io][csv][reader]") {
  std::vector<std::string> cases = {
      "0", "-0", "+0", "0.0", "-0.0", "5.", ".5", "-.5", "+.5", "00000000000000000000000001.5", "1.000000000000000000000",
      "0.1", "0.2", "0.3", "-0.123456", "123.456", "12345.67", "0.99876", "-0.01093",
      "9007199254740992", "9007199254740993", "9007199254740991", "900719925474099.2", "900719925474099.3",
      "90071992547409.92", "18446744073709551615", "18446744073709551616", "99999999999999999999",
      "1234567890123456789", "0.0000000000000000000001", "0.00000000000000000000001", "1.7976931348623157e308",
      "4.9e-324", "2.2250738585072014e-308", "123456789012345678901234567890", "0.30000000000000004",
      "1e22", "1e23", "8.5", "0.5e1", "1E-5", "7.0e+2", "3.141592653589793238462643383279"};
  std::mt19937_64 rng{18};
  for (int i = 0; i < 200000; ++i) {
    // Short decimals like the trials' (the fast path), long ones (both sides of its limits), exponents.
    const int shape = static_cast<int>(rng() % 8);
    const char* sign = rng() % 3 == 0 ? "-" : (rng() % 7 == 0 ? "+" : "");
    const int a = static_cast<int>(rng() % (shape < 5 ? 6 : 24)), b = static_cast<int>(rng() % (shape < 5 ? 7 : 26));
    std::string s(sign);
    s += digits(rng, a);
    if (b > 0 || rng() % 5 == 0) {
      s += '.';
      s += digits(rng, b);
    }
    if (a == 0 && b == 0) s += '0';
    if (shape == 7) {
      s += 'e';
      s += std::to_string(static_cast<int>(rng() % 60) - 30);
    }
    cases.push_back(s);
  }
  std::size_t compared = 0;
  for (const auto& s : cases) {
    INFO(s);
    double v = 0;
    const auto truth = strtod_whole(s);
    REQUIRE(truth.has_value());
    REQUIRE(io::parse_double(s, v));
    if (!same_bits(v, *truth)) FAIL_CHECK(s << ": " << v << " but strtod gives " << *truth);
    ++compared;
  }
  CHECK(compared == cases.size());
  SECTION("what is not a number stays refused") {
    double v = 0;
    for (const char* s : {".", "-", "+", "-.", "1..2", "1.2.3", "--1", "+-1", "1-", "1 2", "1\t", "0x1p3", "1,5", "١"}) {
      INFO(s);
      CHECK_FALSE(io::parse_double(s, v));
    }
  }
}

namespace {

struct Row {
  std::vector<std::string> fields;
  std::size_t line{0}, end_column{0};
  std::vector<std::size_t> columns;
};

struct Reading {
  std::vector<Row> rows;
  std::string error;  ///< what() of the InputError that ended the reading, if any
  std::size_t header_fields{0};
};

Reading read_all(const std::string& path, io::Delimiter d, bool fast, std::size_t buffer) {
  Reading out;
  try {
    io::CsvOptions o;
    o.delimiter = d;
    o.fast_rows = fast;
    io::CsvReader r(path, o, buffer);
    out.header_fields = r.header().size();
    std::vector<std::string_view> f;
    while (r.next(f)) {
      Row row;
      for (std::size_t i = 0; i < f.size(); ++i) {
        row.fields.emplace_back(f[i]);
        row.columns.push_back(r.column(i));
      }
      row.line = r.line();
      row.end_column = r.end_column();
      out.rows.push_back(std::move(row));
    }
  } catch (const io::InputError& e) {
    out.error = e.what();
  }
  return out;
}

void check_same(const Reading& fast, const Reading& general) {
  CHECK(fast.error == general.error);
  CHECK(fast.header_fields == general.header_fields);
  REQUIRE(fast.rows.size() == general.rows.size());
  for (std::size_t i = 0; i < fast.rows.size(); ++i) {
    INFO("row " << i);
    CHECK(fast.rows[i].fields == general.rows[i].fields);
    CHECK(fast.rows[i].columns == general.rows[i].columns);
    CHECK(fast.rows[i].line == general.rows[i].line);
    CHECK(fast.rows[i].end_column == general.rows[i].end_column);
  }
}

}  // namespace

TEST_CASE("the SIMD row splitter gives the general splitter's fields, columns and errors", "[io][csv][reader]") {
  TempDir d;
  SECTION("plain rows: exactly the fields they were made of, across buffer refills") {
    std::mt19937_64 rng{4};
    std::string text = "a,b,c,d,e,f,g\n";
    std::vector<std::vector<std::string>> made;
    for (int i = 0; i < 20000; ++i) {
      std::vector<std::string> row;
      std::string line;
      for (int k = 0; k < 7; ++k) {
        std::string f;
        if (rng() % 9 != 0) {
          if (rng() % 2) f += '-';
          f += digits(rng, 1 + static_cast<int>(rng() % 40 == 0 ? 30 : rng() % 5));
          f += '.';
          f += digits(rng, static_cast<int>(rng() % 7));
        }
        line += (k ? "," : "") + f;
        row.push_back(f);
      }
      text += line + (i % 3 == 0 ? "\r\n" : "\n");
      made.push_back(row);
    }
    write_file(d / "plain.csv", text);
    for (const std::size_t buffer : {std::size_t{4096}, std::size_t{1} << 20}) {
      const auto fast = read_all(d / "plain.csv", io::Delimiter::kComma, true, buffer);
      const auto general = read_all(d / "plain.csv", io::Delimiter::kComma, false, buffer);
      REQUIRE(fast.error.empty());
      REQUIRE(fast.rows.size() == made.size());
      for (std::size_t i = 0; i < made.size(); ++i) {
        REQUIRE(fast.rows[i].fields == made[i]);
        REQUIRE(fast.rows[i].line == i + 2);
      }
      check_same(fast, general);
    }
  }
  SECTION("hostile files") {
    const std::string hdr = "t_s,x,y\n";
    const std::vector<std::string> files = {
        hdr + "1,2,3",                                       // no final newline
        hdr + "1,2,3\r\n4,5,6\r\n",                         // CRLF
        hdr + "1,2,3\r4,5,6\n",                             // a CR inside a line
        hdr + "1,2,3\n4,5\n",                               // too few fields
        hdr + "1,2,3\n4,5,6,7\n",                           // too many
        hdr + "1,2,3\n,,\n\n   \n\t\n4,5,6\n",              // empty fields, blank lines
        hdr + "1, 2 ,3\n\"4\",\"5\"\"\",6\n",               // blanks and quotes
        hdr + "1,\"2,3\n",                                  // unterminated quote
        hdr + "1,\"2\"x,3\n",                               // text after a quote
        hdr + std::string("1,\0,3\n4,5\0\0,6\n", 14),       // NUL bytes
        hdr + "1,2," + std::string(20000, '9') + "\n7,8,9\n",  // a line longer than the buffer
        hdr + std::string(5000, '\n') + "1,2,3\n",          // many blank lines
        hdr + "1,2,3\r",                                    // a final CR without LF
        hdr + "1,2,3\r\r\n",                                // CR CR LF
        std::string("\xEF\xBB\xBF") + hdr + "1,2,3\n",      // BOM
        "t_s;x;y\n1;2;3\n4;5,5;6\n7;8\n",                   // ';'
        "t_s\tx\ty\n1\t2\t3\n4\t 5\t6\n7\t8\t9\t\n",        // tab
    };
    for (std::size_t i = 0; i < files.size(); ++i) {
      INFO("file " << i);
      const std::string p = d / ("h" + std::to_string(i).append(".csv"));
      write_file(p, files[i]);
      for (const auto delim : {io::Delimiter::kAuto, io::Delimiter::kComma}) {
        check_same(read_all(p, delim, true, 4096), read_all(p, delim, false, 4096));
      }
    }
  }
  SECTION("random hostile bytes, rows of every length") {
    std::mt19937_64 rng{99};
    const char alphabet[] = {'1', '2', '.', '-', ',', ';', '\t', ' ', '"', '\r', '\n', '\0', 'x', 'e', '\xC3'};
    for (int file = 0; file < 300; ++file) {
      std::string text = file % 2 ? "a;b;c\n" : "a,b,c,d\n";
      const int rows = 1 + static_cast<int>(rng() % 60);
      for (int r = 0; r < rows; ++r) {
        const int len = static_cast<int>(rng() % (r % 10 == 0 ? 200 : 40));
        for (int k = 0; k < len; ++k) {
          // Mostly well-formed, so that many rows reach the fast path and its limits.
          const bool plain = rng() % 10 != 0;
          text += plain ? "0123456789,"[rng() % 11] : alphabet[rng() % sizeof alphabet];
        }
        if (rng() % 4 != 0 || r + 1 < rows) text += rng() % 5 == 0 ? "\r\n" : "\n";
      }
      const std::string p = d / ("r" + std::to_string(file).append(".csv"));
      write_file(p, text);
      INFO("file " << file);
      for (const auto delim : {io::Delimiter::kAuto, io::Delimiter::kComma}) {
        check_same(read_all(p, delim, true, 4096), read_all(p, delim, false, 4096));
      }
    }
  }
}

namespace {

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

/// `gyrogonio estimate` with the trial on standard input (no read-ahead: the one-thread loop).
clitest::Run run_on_stdin(const std::string& trial, const std::string& scratch) {
  const std::string o = scratch + "/.stdin_out", e = scratch + "/.stdin_err";
  const std::string cmd = clitest::shell_quote(GYROGONIO_EXE) + " estimate - -o - <" + clitest::shell_quote(trial) +
                          " >" + clitest::shell_quote(o) + " 2>" + clitest::shell_quote(e);
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), clitest::read_file(o), clitest::read_file(e)};
}

}  // namespace

TEST_CASE("estimate reading a file ahead writes and reports what the one-thread loop does", "[cli][reader]") {
  TempDir d;
  // Long enough for many of RowPipe's blocks; each case breaks one row far past the rate probe.
  std::string rows = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps\n";
  const int n = 12000;
  std::vector<std::string> lines;
  for (int k = 0; k < n; ++k) {
    const double t = k / 100.0, a = 0.3 * std::sin(t), b = 0.5 * std::sin(0.7 * t);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%.2f,%.5f,%.5f,%.3f,%.5f,%.5f,%.3f", t, std::cos(a), -std::sin(a),
                  17.2 * std::cos(t), std::cos(b), -std::sin(b), 20.1 * std::cos(0.7 * t));
    lines.emplace_back(buf);
  }
  struct Case {
    const char* name;
    int row;           // the line changed (0: none)
    const char* text;  // what it becomes
  };
  for (const Case c : {Case{"clean", 0, ""}, Case{"non-numeric", 5000, "50.00,0.9,x,1,1,0,1"},
                       Case{"ragged", 9001, "90.01,1,0,1"}, Case{"time back", 4097, "1.00,1,0,1,1,0,1"},
                       Case{"last row", n - 1, "119.99,1,0,1,1,0"}, Case{"NaN cell", 7000, "70.00,nan,0,1,1,0,1"}}) {
    INFO(c.name);
    std::string text = rows;
    for (int k = 0; k < n; ++k) text += (c.row != 0 && k == c.row ? std::string(c.text) : lines[static_cast<std::size_t>(k)]) + "\n";
    const std::string trial = d / "trial.csv";
    write_file(trial, text);
    const auto ahead = clitest::run({"estimate", trial, "-o", "-"}, d.path.string());
    const auto alone = run_on_stdin(trial, d.path.string());
    CHECK(ahead.rc == alone.rc);
    CHECK(ahead.rc == (c.row == 0 || std::string(c.name) == "NaN cell" ? 0 : 3));
    CHECK(ahead.out == alone.out);
    CHECK(replace_all(ahead.err, trial, "-") == alone.err);
    if (ahead.rc == 0) CHECK(std::count(ahead.out.begin(), ahead.out.end(), '\n') == n + 1);
  }
}
