// SPDX-License-Identifier: BSD-3-Clause
// The shared libraries phd_render loads on first use (render/dynamic_library.h) rather than links:
// OSMesa on the first create_osmesa_context(), FFmpeg's libavutil, libavcodec and libavformat on the
// first VideoWriter. Their sonames are those of the headers compiled against (FFmpeg: the headers'
// LIBAV*_VERSION_MAJOR; OSMesa: the SONAME of the library pkg-config found at configure time).
#pragma once

#include "render/dynamic_library.h"

namespace phd::render {

LibraryName osmesa_library();
LibraryName avutil_library();
LibraryName avcodec_library();
LibraryName avformat_library();

// Opens the library (libraries) and looks up every function phd_render calls in it, as the first
// context (video) does, then closes them again; throws MissingLibraryError like the first use would.
// For tests and diagnostics: the function tables themselves are loaded once per process, by first use.
void probe_osmesa(const LibraryName& osmesa);
void probe_ffmpeg(const LibraryName& avutil, const LibraryName& avcodec, const LibraryName& avformat);

}  // namespace phd::render
