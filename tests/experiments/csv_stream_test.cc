// SPDX-License-Identifier: BSD-3-Clause
// CsvStream: the bytes of CsvTable::write for the same rows, and write errors named by the final target.
#include "experiments/csv_stream.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "experiments/output.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("phdlab_csv_stream_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// Columns of awkward numbers: shortest round-trip forms of every size, signs, zeros, subnormals, NaN, inf.
std::vector<std::vector<double>> columns(size_t rows, size_t cols) {
  std::vector<std::vector<double>> c(cols, std::vector<double>(rows));
  for (size_t j = 0; j < cols; ++j) {
    for (size_t i = 0; i < rows; ++i) {
      const double x = static_cast<double>(i) * 1e-3;
      switch ((i + j) % 7) {
        case 0: c[j][i] = x; break;
        case 1: c[j][i] = -std::sin(x * (j + 1)) * 1e-7; break;
        case 2: c[j][i] = std::exp(x) * 1e12; break;
        case 3: c[j][i] = i % 11 == 0 ? -0.0 : 1.0 / 3.0; break;
        case 4: c[j][i] = std::numeric_limits<double>::denorm_min() * static_cast<double>(i); break;
        case 5: c[j][i] = i % 13 == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.1 * static_cast<double>(i); break;
        default: c[j][i] = i % 17 == 0 ? -std::numeric_limits<double>::infinity() : std::cos(x) * 123.456; break;
      }
    }
  }
  return c;
}

std::string streamed(const fs::path& p, const std::vector<std::string>& names,
                     const std::vector<std::vector<double>>& cols, int decimate) {
  CsvStream s(p.string(), "target", names);
  const size_t rows = cols.empty() ? 0 : cols.front().size();
  std::vector<double> row(cols.size());
  for (size_t i = 0; i < rows; ++i) {
    if (i % decimate != 0) continue;
    for (size_t j = 0; j < cols.size(); ++j) row[j] = cols[j][i];
    s.row(row.data());
  }
  s.close();
  return slurp(p);
}

std::string tabled(const fs::path& p, const std::vector<std::string>& names,
                   const std::vector<std::vector<double>>& cols, int decimate) {
  CsvTable t;
  for (size_t j = 0; j < cols.size(); ++j) t.add(names[j], cols[j]);
  t.write(p.string(), decimate);
  return slurp(p);
}

TEST(CsvStream, SameBytesAsCsvTableWrite) {
  const fs::path d = scratch("same");
  const std::vector<std::string> names{"t_s", "q_rad", "tau_Nm", "x", "y", "z", "w", "v", "u", "a", "b", "c", "d", "e", "f"};
  // 30000 rows x 15 columns: several buffer flushes, and a last partial buffer.
  for (int decimate : {1, 3, 10}) {
    SCOPED_TRACE("decimate " + std::to_string(decimate));
    const auto cols = columns(30000, names.size());
    const std::string a = streamed(d / "a.csv", names, cols, decimate);
    const std::string b = tabled(d / "b.csv", names, cols, decimate);
    EXPECT_GT(a.size(), 100000u);
    EXPECT_EQ(a, b);
  }
}

// write_shortest against the library it replaces, character for character.
void expect_as_to_chars(double x, int& failures) {
  char want[64], got[64];
  char* want_end = std::to_chars(want, want + sizeof want, x).ptr;
  char* got_end = write_shortest(got, x);
  const std::string a(want, want_end), b(got, got_end);
  if (a != b && ++failures <= 10) ADD_FAILURE() << "std::to_chars gives " << a << ": write_shortest gives " << b;
}

TEST(WriteShortest, SameCharactersAsStdToChars) {
  int failures = 0;
  std::mt19937_64 rng(14);
  // Every exponent and bit pattern: random bits (subnormals, NaNs and infinities among them).
  for (int i = 0; i < 400000; ++i) {
    const std::uint64_t bits = rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    expect_as_to_chars(x, failures);
  }
  // Magnitudes of a time series, with the scientific/fixed boundary at 1e-4 and 1e-5 inside.
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 200000; ++i) expect_as_to_chars(normal(rng) * std::pow(10.0, static_cast<int>(rng() % 24) - 12), failures);
  for (int k = 0; k < 100000; ++k) {
    expect_as_to_chars(k * 1e-3, failures);  // sample times
    expect_as_to_chars(-k * 1e-7, failures);
  }
  // The shorter rounding interval of every power of two, the tie rules at every power of ten.
  for (int e = -1074; e <= 1023; ++e) {
    const double p = std::ldexp(1.0, e);
    for (double x : {p, -p, std::nextafter(p, 0.0), std::nextafter(p, 2.0 * p)}) expect_as_to_chars(x, failures);
  }
  for (int e = -323; e <= 308; ++e) {
    const double p = std::pow(10.0, e);
    for (double x : {p, std::nextafter(p, 0.0), std::nextafter(p, 2.0 * p), 1.5 * p, -9.5 * p, p / 3.0}) {
      expect_as_to_chars(x, failures);
    }
  }
  for (double x : {0.0, -0.0, 1.0, -1.0, 0.1, 1e-4, 1.2e-4, 1e-5, 1.25e-5, 100000.0, 1e16, 1e22, 1e23, 123456789012345680000.0,
                   9007199254740993.0, 0.30000000000000004, 5e-324, 2.2250738585072014e-308,
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    expect_as_to_chars(x, failures);
  }
  EXPECT_EQ(failures, 0);
}

// Rows that repeat magnitudes with either sign, near and beyond the look-back, NaNs and zeros among them.
TEST(CsvStream, RepeatedMagnitudesInARowSameBytesAsCsvTable) {
  const fs::path d = scratch("repeats");
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal(0.0, 1.0);
  const size_t cols = 40, rows = 3000;
  std::vector<std::vector<double>> c(cols, std::vector<double>(rows));
  for (size_t i = 0; i < rows; ++i) {
    const double specials[] = {nan, -nan, inf, -inf, 0.0, -0.0, 1e300, -5e-324, 123456789012345680000.0, 42.0};
    for (size_t j = 0; j < cols; ++j) {
      const size_t from = rng() % (j + 1);  // an earlier column (or this one: a fresh number)
      const double sign = rng() % 2 ? -1.0 : 1.0;
      c[j][i] = from < j ? sign * c[from][i] : (rng() % 5 == 0 ? specials[rng() % 10] : normal(rng) * std::pow(10.0, static_cast<int>(rng() % 12) - 6));
    }
  }
  const std::vector<std::string> names(cols, "x");
  EXPECT_EQ(streamed(d / "a.csv", names, c, 1), tabled(d / "b.csv", names, c, 1));
}

TEST(CsvStream, HeaderOnlyAndOneColumnMatchCsvTable) {
  const fs::path d = scratch("small");
  EXPECT_EQ(streamed(d / "a.csv", {"t_s", "q_rad"}, columns(0, 2), 1), tabled(d / "b.csv", {"t_s", "q_rad"}, columns(0, 2), 1));
  EXPECT_EQ(streamed(d / "c.csv", {"t_s"}, columns(5, 1), 1), tabled(d / "d.csv", {"t_s"}, columns(5, 1), 1));
  EXPECT_EQ(slurp(d / "a.csv"), "t_s,q_rad\n");
}

TEST(CsvStream, ANameWithACommaOrQuoteIsQuotedAsCsvTableQuotesIt) {
  // Column names come from a user's URDF joints: "l'kn,ee" must not add a column to the header.
  const fs::path d = scratch("quoted");
  const std::vector<std::string> names{"t_s", "q_l'kn,ee_rad", "say \"hi\""};
  EXPECT_EQ(streamed(d / "a.csv", names, columns(3, 3), 1), tabled(d / "b.csv", names, columns(3, 3), 1));
  EXPECT_EQ(slurp(d / "a.csv").substr(0, slurp(d / "a.csv").find('\n')), "t_s,\"q_l'kn,ee_rad\",\"say \"\"hi\"\"\"");
}

TEST(CsvStream, WriteErrorNamesTheTargetNotTheTemporaryFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  CsvStream s("/dev/full", "runs/x/case/timeseries.csv", {"a", "b"});
  try {
    for (int i = 0; i < 100000; ++i) s.row({1.0 * i, 2.0});
    s.close();
    FAIL() << "no error on a full device";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("runs/x/case/timeseries.csv"), std::string::npos) << m;
    EXPECT_NE(m.find("cannot write"), std::string::npos) << m;
    EXPECT_EQ(m.find("/dev/full"), std::string::npos) << m;
  }
}

TEST(CsvStream, OpenErrorNamesTheTarget) {
  const fs::path d = scratch("open");
  try {
    CsvStream s((d / "no" / "such" / "folder.csv").string(), "out/case/timeseries.csv", {"a"});
    FAIL() << "opened a file in a missing folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out/case/timeseries.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace phd::exp
