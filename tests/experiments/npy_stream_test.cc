// SPDX-License-Identifier: BSD-3-Clause
// Timeseries streams: NpyStream's .npy layout (what numpy's reader checks: magic, version, header length,
// 64-byte alignment, the dict), its data bytes, and open_timeseries_stream's file names and errors.
#include "experiments/npy_stream.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "experiments/output.h"
#include "experiments/row_stream.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("phdlab_npy_stream_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

struct Parsed {
  int major = 0;
  std::size_t header_bytes = 0;  // magic to '\n' included
  std::string dict;              // without the padding and '\n'
};

// The header as numpy's reader sees it; fails the test on any layout error.
Parsed parse(const std::string& file) {
  Parsed p;
  EXPECT_GE(file.size(), 12u);
  if (file.size() < 12) return p;
  EXPECT_EQ(file.substr(0, 6), "\x93NUMPY");
  p.major = file[6];
  EXPECT_EQ(file[7], '\0');
  std::size_t len = 0;
  const std::size_t width = p.major == 1 ? 2 : 4;
  for (std::size_t b = 0; b < width; ++b) len |= std::size_t{static_cast<unsigned char>(file[8 + b])} << (8 * b);
  p.header_bytes = 8 + width + len;
  EXPECT_EQ(p.header_bytes % 64, 0u) << "numpy aligns the data to 64 bytes";
  EXPECT_LE(p.header_bytes, file.size());
  if (p.header_bytes > file.size()) return p;
  EXPECT_EQ(file[p.header_bytes - 1], '\n');
  std::string d = file.substr(8 + width, len - 1);
  d.erase(d.find_last_not_of(' ') + 1);
  p.dict = d;
  return p;
}

TEST(NpyStream, HeaderNamesEveryFieldAndTheRowCount) {
  const fs::path f = scratch("rows") / "t.npy";
  NpyStream s(f.string(), "out/case/timeseries.npy", {"t_s", "q_rad"});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double rows[3][2] = {{0.0, -0.0}, {1e-300, -1.5}, {nan, std::numeric_limits<double>::infinity()}};
  for (const auto& r : rows) s.row(r);
  s.close();
  const std::string file = slurp(f);
  const Parsed p = parse(file);
  EXPECT_EQ(p.major, 1);
  EXPECT_EQ(p.dict, "{'descr': [('t_s', '<f8'), ('q_rad', '<f8')], 'fortran_order': False, 'shape': (3,), }");
  ASSERT_EQ(file.size(), p.header_bytes + sizeof rows);
  EXPECT_EQ(std::memcmp(file.data() + p.header_bytes, rows, sizeof rows), 0) << "the doubles' bytes, rows in order";
}

TEST(NpyStream, HeaderKeepsItsLengthForAnyRowCount) {
  const std::vector<std::string> names{"a", "b", "c"};
  const std::size_t n = NpyStream::header(names, 0).size();
  EXPECT_EQ(NpyStream::header(names, 1).size(), n);
  EXPECT_EQ(NpyStream::header(names, std::numeric_limits<std::uint64_t>::max()).size(), n);
  EXPECT_NE(NpyStream::header(names, std::numeric_limits<std::uint64_t>::max()).find("(18446744073709551615,)"), std::string::npos);
}

TEST(NpyStream, NoRowsIsAnEmptyArray) {
  const fs::path f = scratch("empty") / "t.npy";
  NpyStream s(f.string(), "t", {"t_s"});
  s.close();
  const std::string file = slurp(f);
  const Parsed p = parse(file);
  EXPECT_NE(p.dict.find("'shape': (0,)"), std::string::npos) << p.dict;
  EXPECT_EQ(file.size(), p.header_bytes);
}

TEST(NpyStream, QuotesAreEscapedAndUtf8NamesGiveFormat3) {
  // Joint names come from a user's URDF: a quote must not end the Python literal early.
  EXPECT_NE(NpyStream::header({"q_it's_rad", "a\\b"}, 0).find("[('q_it\\'s_rad', '<f8'), ('a\\\\b', '<f8')]"), std::string::npos);
  EXPECT_EQ(parse(NpyStream::header({"q_it's_rad"}, 0)).major, 1);
  EXPECT_EQ(parse(NpyStream::header({"q_kn\xc3\xa4" "e_rad"}, 0)).major, 3) << "a UTF-8 header is format 3.0";
}

TEST(NpyStream, AHeaderOver64KiBIsFormat2) {
  std::vector<std::string> names;
  for (int i = 0; i < 5000; ++i) names.push_back("column_number_" + std::to_string(i));
  const Parsed p = parse(NpyStream::header(names, 7));
  EXPECT_EQ(p.major, 2);
  EXPECT_GT(p.header_bytes, 65536u);
  EXPECT_NE(p.dict.find("'shape': (7,)"), std::string::npos);
}

TEST(NpyStream, WriteErrorNamesTheTargetNotTheTemporaryFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  try {
    NpyStream s("/dev/full", "runs/x/case/timeseries.npy", {"a", "b"});
    for (int i = 0; i < 200000; ++i) s.row({1.0 * i, 2.0});
    s.close();
    FAIL() << "no error on a full device";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("runs/x/case/timeseries.npy"), std::string::npos) << m;
    EXPECT_NE(m.find("cannot write"), std::string::npos) << m;
    EXPECT_EQ(m.find("/dev/full"), std::string::npos) << m;
  }
}

TEST(TimeseriesStream, FormatGivesTheFileAndItsFinalPath) {
  const fs::path d = scratch("outdir");
  OutputDir out((d / "run").string());
  fs::create_directories(out.path("case"));
  for (TimeseriesFormat f : {TimeseriesFormat::kCsv, TimeseriesFormat::kNpy}) {
    auto s = open_timeseries_stream(out, "case", {"t_s"}, f);
    const std::string name = std::string("timeseries.") + timeseries_format_name(f);
    EXPECT_EQ(s->target(), out.final_path() + "/case/" + name);
    s->row({0.5});
    s->close();
    EXPECT_TRUE(fs::exists(out.path("case/" + name))) << name;
  }
  EXPECT_EQ(slurp(out.path("case/timeseries.csv")), "t_s\n0.5\n");
  EXPECT_EQ(timeseries_format_from_name("npy"), TimeseriesFormat::kNpy);
  EXPECT_EQ(timeseries_format_from_name("csv"), TimeseriesFormat::kCsv);
}

}  // namespace
}  // namespace phd::exp
