// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/figure_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "physics/errors.h"
#include "render/font.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

render::Figure small_figure(double slope) {
  render::Figure f;
  f.width_px = 240;
  f.height_px = 160;
  f.title = "slope ";
  f.title += std::to_string(slope);
  f.axes.resize(1);
  f.axes[0].x = {"x [s]", false, std::nullopt, std::nullopt};
  f.axes[0].y = {"y [rad]", false, std::nullopt, std::nullopt};
  render::Series s;
  s.label = "line";
  s.x.reserve(50);
  s.y.reserve(50);
  for (int i = 0; i < 50; ++i) {
    s.x.push_back(0.1 * i);
    s.y.push_back(slope * 0.1 * i * (1.0 + 0.3 * ((i * 7) % 5)));
  }
  f.axes[0].series.push_back(s);
  return f;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// "f<i><ext>", built by appending (GCC 12's -Wrestrict misreads "f" + std::to_string(i)).
std::string figure_name(int i, const char* ext) {
  std::string name = "f";
  name += std::to_string(i);
  name += ext;
  return name;
}

std::vector<FigureFile> files_in(const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<FigureFile> files;
  for (int i = 0; i < 3; ++i) files.push_back({small_figure(1.0 + i), (dir / figure_name(i, "")).string()});
  return files;
}

TEST(FigureFiles, TheSameBytesOnOneThreadAndOnThree) {
  const fs::path root = fs::path(::testing::TempDir()) / "phd_figure_files";
  fs::remove_all(root);
  write_figure_files(files_in(root / "serial"), render::kDefaultFontPath, 1);
  write_figure_files(files_in(root / "parallel"), render::kDefaultFontPath, 3);
  for (int i = 0; i < 3; ++i) {
    for (const char* ext : {".png", ".svg"}) {
      const std::string name = figure_name(i, ext);
      const std::string a = bytes(root / "serial" / name), b = bytes(root / "parallel" / name);
      EXPECT_FALSE(a.empty()) << name;
      EXPECT_TRUE(a == b) << name << " differs between 1 and 3 threads";
    }
  }
  EXPECT_FALSE(bytes(root / "serial" / "f0.png") == bytes(root / "serial" / "f1.png"));
  fs::remove_all(root);
}

TEST(FigureFiles, TheFirstUnwritableFigureInListOrderIsReported) {
  const fs::path root = fs::path(::testing::TempDir()) / "phd_figure_files_bad";
  fs::remove_all(root);
  std::vector<FigureFile> files = files_in(root);
  files[1].stem = (root / "missing_a" / "f1").string();
  files[2].stem = (root / "missing_b" / "f2").string();
  for (int jobs : {1, 3}) {
    try {
      write_figure_files(files, render::kDefaultFontPath, jobs);
      ADD_FAILURE() << "no error with " << jobs << " threads";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("missing_a"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace phd::exp
