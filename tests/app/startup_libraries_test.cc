// SPDX-License-Identifier: BSD-3-Clause
// phdlab starts without OSMesa (and its LLVM) or FFmpeg: render/ loads them when a run first draws or
// encodes (render/dynamic_library.h). Linked, they were most of the start-up of every phdlab process.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace {

TEST(Startup, PhdlabDoesNotLinkOsMesaOrFfmpeg) {
  std::FILE* p = popen("ldd " PHDLAB_BIN " 2>&1", "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << out;
  ASSERT_NE(out.find("libc.so.6"), std::string::npos) << out;
  for (const char* lib : {"libOSMesa", "libLLVM", "libavcodec", "libavformat", "libavutil"}) {
    EXPECT_EQ(out.find(lib), std::string::npos) << lib << " is linked:\n" << out;
  }
}

}  // namespace
