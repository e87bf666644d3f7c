// SPDX-License-Identifier: BSD-3-Clause
#include "render/gl_context.h"  // glcorearb.h first: gl.h (from osmesa.h) would hide its 1.x typedefs

#include <GL/osmesa.h>  // declarations only: the functions come from dlopen (osmesa())
#include <sched.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "render/lazy_libraries.h"

#ifndef PHD_OSMESA_SONAME
#error "PHD_OSMESA_SONAME (e.g. \"libOSMesa.so.8\") comes from render/CMakeLists.txt"
#endif

namespace phd::render {

std::string GlContext::description() {
  const GlApi& g = gl();
  auto str = [&](GLenum e) {
    const GLubyte* s = g.GetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return kind() + ": " + str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
}

const GlApi& GlContext::gl() {
  if (!api_) {
    auto api = std::make_unique<GlApi>();
#define PHD_GL_LOAD(type, name)                                                   \
  api->name = reinterpret_cast<type>(proc_address("gl" #name));                  \
  if (api->name == nullptr) throw std::runtime_error("OpenGL function gl" #name " is not available");
    PHD_GL_FUNCTIONS(PHD_GL_LOAD)
#undef PHD_GL_LOAD
    api_ = std::move(api);
  }
  return *api_;
}

LibraryName osmesa_library() { return {PHD_OSMESA_SONAME, PHD_OSMESA_PACKAGE, "for offscreen OpenGL drawing"}; }

namespace {

// The OSMesa functions phd_render calls (GL itself comes through OSMesaGetProcAddress).
#define PHD_OSMESA_FUNCTIONS(X) \
  X(OSMesaCreateContextAttribs) X(OSMesaMakeCurrent) X(OSMesaDestroyContext) X(OSMesaGetProcAddress)

struct OsMesaApi {
  DynamicLibrary library;
#define PHD_OSMESA_MEMBER(name) decltype(&::name) name;
  PHD_OSMESA_FUNCTIONS(PHD_OSMESA_MEMBER)
#undef PHD_OSMESA_MEMBER
  explicit OsMesaApi(const LibraryName& name)
      : library(name)
#define PHD_OSMESA_INIT(name) , name(library.function<decltype(&::name)>(#name))
        PHD_OSMESA_FUNCTIONS(PHD_OSMESA_INIT)
#undef PHD_OSMESA_INIT
  {
  }
};

// Loaded by the first context of the process and kept to its end (never unloaded: llvmpipe's threads
// and Mesa's exit handlers live in it). A failed load throws and is retried by the next call.
const OsMesaApi& osmesa() {
  static const OsMesaApi* api = new OsMesaApi(osmesa_library());
  return *api;
}

// llvmpipe's rasteriser threads, unless the user set LP_NUM_THREADS: one more than the cores. Its tiles
// are shared out in bins, and with exactly one thread per core a core idles while the other finishes the
// last tiles of a pass; measured on 2 cores: a 1280x720 video (render + encoder thread) 0.49-0.51 s per
// s with 3 threads against 0.52-0.56 with 2, single frames unchanged within noise. Read by Mesa when the
// first context is created.
// Once per process, before any other thread could read the environment (contexts are made on the main
// thread). Cores: those this process may run on (affinity), not all the machine's.
void default_rasteriser_threads() {
  static std::once_flag once;
  std::call_once(once, [] {
    cpu_set_t set;
    CPU_ZERO(&set);
    int cores = sched_getaffinity(0, sizeof(set), &set) == 0 ? CPU_COUNT(&set) : 0;
    if (cores <= 0) cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    setenv("LP_NUM_THREADS", std::to_string(cores + 1).c_str(), /*overwrite=*/0);  // a user's value stays
  });
}

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext() : buffer_(kSize * kSize * 4) {
    default_rasteriser_threads();
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = osmesa().OSMesaCreateContextAttribs(attribs, nullptr);
    if (ctx_ == nullptr) throw std::runtime_error("OSMesa: cannot create an OpenGL 3.3 core context");
    make_current();
  }
  ~OsMesaContext() override { osmesa().OSMesaDestroyContext(ctx_); }

  void make_current() override {
    if (!osmesa().OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, kSize, kSize)) {
      throw std::runtime_error("OSMesa: cannot make the context current");
    }
  }
  void* proc_address(const char* name) override { return reinterpret_cast<void*>(osmesa().OSMesaGetProcAddress(name)); }

 protected:
  std::string kind() const override { return "OSMesa"; }

 private:
  static constexpr int kSize = 16;
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> create_osmesa_context() { return std::make_unique<OsMesaContext>(); }

void probe_osmesa(const LibraryName& osmesa) { OsMesaApi api(osmesa); }

}  // namespace phd::render
