// SPDX-License-Identifier: BSD-3-Clause
// Shared libraries loaded when first needed (dlopen) instead of at program start: OSMesa (with LLVM) and
// FFmpeg cost most of a `phdlab` process's start-up when linked, and most runs never draw or encode.
//
// A DynamicLibrary is an open handle (closed by its destructor); function<F>() looks a function up by
// name. A library once loaded stays mapped to the end of the process (RTLD_NODELETE), closed or not:
// Mesa's llvmpipe keeps threads and exit handlers in it, and LeakSanitizer's suppressions name libraries
// by their module (tests/sanitizers/lsan.supp), which an unloaded library no longer has.
// Both throw MissingLibraryError with one line naming the library, the Debian package that provides it
// and dlerror(). The function tables built on it (render/osmesa_context.cc, render/video_writer.cc) are
// loaded once per process, on first use, and kept until the process ends.
#pragma once

#include <stdexcept>
#include <string>

namespace phd::render {

// A shared library PHD Lab needs at run time is missing or unusable (not a bug, not bad input): the
// message says which Debian package to install. The CLI prints it without "internal error", exit status 4.
class MissingLibraryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which library to load and how to tell the user to get it.
struct LibraryName {
  std::string soname;   // "libOSMesa.so.8": the file name dlopen looks up
  std::string package;  // "libosmesa6": the Debian package that provides it
  std::string purpose;  // "to draw scenes": what the library is needed for, for the message
};

class DynamicLibrary {
 public:
  // dlopen(soname, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE). Throws MissingLibraryError:
  // "cannot load libOSMesa.so.8 (to draw scenes; Debian package libosmesa6): <dlerror>".
  explicit DynamicLibrary(LibraryName name);
  ~DynamicLibrary();
  DynamicLibrary(const DynamicLibrary&) = delete;
  DynamicLibrary& operator=(const DynamicLibrary&) = delete;

  // The function `symbol` as a pointer of type F. Throws MissingLibraryError naming the library, its
  // package and the symbol when the library lacks it.
  template <class F>
  F function(const char* symbol) const {
    return reinterpret_cast<F>(address(symbol));
  }
  const LibraryName& name() const { return name_; }

 private:
  void* address(const char* symbol) const;

  LibraryName name_;
  void* handle_ = nullptr;
};

}  // namespace phd::render
