// SPDX-License-Identifier: BSD-3-Clause
#include "render/dynamic_library.h"

#include <gtest/gtest.h>

#include <string>

#include "render/lazy_libraries.h"

namespace phd::render {
namespace {

// The message of the MissingLibraryError `f` throws; fails the test if it throws nothing.
template <class F>
std::string missing_library_message(F&& f) {
  try {
    f();
  } catch (const MissingLibraryError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no MissingLibraryError";
  return "";
}

void expect_words(const std::string& msg, std::initializer_list<const char*> words) {
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  for (const char* w : words) EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' not in: " << msg;
}

TEST(DynamicLibrary, AMissingLibraryNamesItsPackageAndDlerror) {
  const std::string msg = missing_library_message(
      [] { DynamicLibrary lib({"libphdlab_no_such_library.so.0", "libphdlab-none0", "to test"}); });
  expect_words(msg, {"cannot load libphdlab_no_such_library.so.0", "to test", "Debian package libphdlab-none0",
                     "cannot open shared object file"});
}

TEST(DynamicLibrary, AMissingFunctionIsNamed) {
  const DynamicLibrary libc({"libc.so.6", "libc6", ""});
  EXPECT_NE(libc.function<int (*)(const char*)>("puts"), nullptr);
  expect_words(missing_library_message([&] { libc.function<void (*)()>("phdlab_no_such_function"); }),
               {"libc.so.6 (Debian package libc6)", "no function phdlab_no_such_function"});
}

// The compiled-in names are those of the libraries that are there, and hold every function phd_render
// calls; a library missing under them is reported by its name and package (the first context or
// video of a run would throw the same).
TEST(LazyLibraries, OsMesaLoadsAndAMissingOneIsNamed) {
  const LibraryName osmesa = osmesa_library();
  EXPECT_EQ(osmesa.soname.rfind("libOSMesa.so.", 0), 0u) << osmesa.soname;
  EXPECT_FALSE(osmesa.package.empty());
  probe_osmesa(osmesa);
  LibraryName absent = osmesa;
  absent.soname = "libOSMesa.so.999";
  expect_words(missing_library_message([&] { probe_osmesa(absent); }),
               {"cannot load libOSMesa.so.999", ("Debian package " + osmesa.package).c_str()});
}

TEST(LazyLibraries, FfmpegLoadsAndAMissingOneIsNamed) {
  const LibraryName util = avutil_library(), codec = avcodec_library(), format = avformat_library();
  EXPECT_EQ(codec.soname.rfind("libavcodec.so.", 0), 0u) << codec.soname;
  EXPECT_EQ(format.soname.rfind("libavformat.so.", 0), 0u) << format.soname;
  EXPECT_EQ(util.soname.rfind("libavutil.so.", 0), 0u) << util.soname;
  probe_ffmpeg(util, codec, format);
  LibraryName absent = format;
  absent.soname = "libavformat.so.999";
  expect_words(missing_library_message([&] { probe_ffmpeg(util, codec, absent); }),
               {"cannot load libavformat.so.999", "to write videos", ("Debian package " + format.package).c_str()});
}

}  // namespace
}  // namespace phd::render
