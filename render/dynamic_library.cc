// SPDX-License-Identifier: BSD-3-Clause
#include "render/dynamic_library.h"

#include <dlfcn.h>

#include <algorithm>
#include <utility>

namespace phd::render {
namespace {

// dlerror()'s text on one line (it has none of its own, but the message must stay one line).
std::string last_dl_error() {
  const char* e = dlerror();
  std::string s = e ? e : "unknown dlopen error";
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

std::string described(const LibraryName& n) {
  std::string about = n.purpose;
  if (!n.package.empty()) about += (about.empty() ? "" : "; ") + std::string("Debian package ") + n.package;
  return n.soname + (about.empty() ? "" : " (" + about + ")");
}

}  // namespace

DynamicLibrary::DynamicLibrary(LibraryName name) : name_(std::move(name)) {
  dlerror();  // clear a stale error
  handle_ = dlopen(name_.soname.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (handle_ == nullptr) throw MissingLibraryError("cannot load " + described(name_) + ": " + last_dl_error());
}

DynamicLibrary::~DynamicLibrary() { dlclose(handle_); }

void* DynamicLibrary::address(const char* symbol) const {
  dlerror();
  void* p = dlsym(handle_, symbol);
  if (p == nullptr) {
    throw MissingLibraryError("cannot use " + described(name_) + ": no function " + symbol + ": " + last_dl_error());
  }
  return p;
}

}  // namespace phd::render
