// SPDX-License-Identifier: BSD-3-Clause
// Output files: written whole through a partial name, only ever as regular files.
#include "physics/output_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "physics/errors.h"

namespace phd {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("phd_output_file_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string get(const fs::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

template <class Fn>
std::string input_error_of(Fn&& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputFile, PartialNamesAreUniqueAndFit) {
  const fs::path d = fresh("names");
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(seen.insert(partial_path((d / "f.png").string())).second);
  const std::string long_name(250, 'x');
  const fs::path p = partial_path((d / long_name).string());
  EXPECT_LE(p.filename().string().size(), 255u);
  EXPECT_EQ(p.parent_path(), d);
}

TEST(OutputFile, WritesRegularFilesAndReplacesThem) {
  const fs::path d = fresh("write");
  write_file_atomically((d / "a.txt").string(), "one");
  write_file_atomically((d / "a.txt").string(), "two");
  EXPECT_EQ(get(d / "a.txt"), "two");
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename(), "a.txt");
}

TEST(OutputFile, NeverReplacesAFolderDeviceFifoOrLink) {
  const fs::path d = fresh("refuse");
  fs::create_directory(d / "dir");
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0600), 0);
  std::ofstream(d / "real") << "keep";
  fs::create_symlink(d / "real", d / "link");
  for (const auto& [target, kind] : std::vector<std::pair<std::string, std::string>>{
           {(d / "dir").string(), "a folder"},
           {(d / "fifo").string(), "a FIFO"},
           {(d / "link").string(), "a symbolic link"},
           {"/dev/null", "a device"}}) {
    const std::string t = target;  // clang 14 cannot capture a structured binding in a lambda
    EXPECT_NE(input_error_of([&] { check_output_target(t, "--out"); }).find(kind), std::string::npos) << t;
    EXPECT_NE(input_error_of([&] { write_file_atomically(t, "x"); }).find(kind), std::string::npos) << t;
  }
  struct stat st{};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null is still the device";
  EXPECT_TRUE(fs::is_directory(d / "dir"));
  EXPECT_TRUE(fs::is_fifo(d / "fifo"));
  EXPECT_TRUE(fs::is_symlink(d / "link"));
  EXPECT_EQ(get(d / "real"), "keep");
  // No partial file is left by a refused commit.
  for (const auto& e : fs::directory_iterator(d)) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  }
}

TEST(OutputFile, ChecksTheFolder) {
  const fs::path d = fresh("folder");
  EXPECT_NE(input_error_of([&] { check_output_target((d / "no" / "f.png").string(), "--out"); }).find("does not exist"),
            std::string::npos);
  EXPECT_NE(input_error_of([&] { check_output_target("", "--out"); }).find("empty"), std::string::npos);
  EXPECT_NE(input_error_of([&] { check_output_target((d / "..").string(), "--out"); }).find("a folder"), std::string::npos);
  EXPECT_EQ(input_error_of([&] { check_output_target((d / "f.png").string(), "--out"); }), "");
}

}  // namespace
}  // namespace phd
