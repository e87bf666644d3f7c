// SPDX-License-Identifier: BSD-3-Clause
// OSMesa and FFmpeg are loaded when a run first draws or encodes (render/dynamic_library.h). When one
// cannot be loaded (here: an empty file of its soname found first through LD_LIBRARY_PATH), phdlab says
// so in one line naming the library, its Debian package and dlerror(), exits 1 and writes nothing.
#include <gtest/gtest.h>

#include "render/lazy_libraries.h"
#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

// A BadInput case whose folder holds lib/<soname of `library`>, an empty file, found before the real one.
BadInput missing(const std::string& name, const std::string& args, const render::LibraryName& library) {
  return {name, args, 4,
          {"phdlab: error: cannot load " + library.soname, "Debian package " + library.package,
           "lib/" + library.soname + ": file too short"},
          [soname = library.soname](const fs::path& d) { write_file(d / "lib" / soname, ""); },
          "LD_LIBRARY_PATH=\"$PWD/lib\""};
}

TEST(MissingLibrary, DrawingWithoutOsMesaIsOneLineAndWritesNothing) {
  expect_refused(missing("no_osmesa_snapshot", "snapshot rod_step --time 0.1 --out s.png", render::osmesa_library()));
  expect_refused(missing("no_osmesa_video", "run rod_step --set sim.duration_s=0.6 --video --quiet --out o",
                         render::osmesa_library()));
}

TEST(MissingLibrary, AVideoWithoutFfmpegIsOneLineAndWritesNothing) {
  expect_refused(missing("no_avformat", "run rod_step --set sim.duration_s=0.6 --video --no-figures --quiet --out o",
                         render::avformat_library()));
}

// Figures are rasterised on the CPU (render/figure_raster.h): a run that writes them needs no OpenGL.
TEST(MissingLibrary, ARunThatNeitherDrawsScenesNorEncodesNeedsNeither) {
  const fs::path d = scratch_dir("no_osmesa_no_figures");
  write_file(d / "lib" / render::osmesa_library().soname, "");
  write_file(d / "lib" / render::avcodec_library().soname, "");
  const CliResult r = phdlab_in(d, "run rod_step --set sim.duration_s=0.6 --quiet --out o",
                                "LD_LIBRARY_PATH=\"$PWD/lib\"");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "o" / "summary.json")) << r.output;
  EXPECT_TRUE(fs::exists(d / "o" / "figures" / "timeseries.png")) << r.output;
}

}  // namespace
}  // namespace phd::test
