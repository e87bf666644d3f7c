// SPDX-License-Identifier: BSD-3-Clause
#include "render/glfw_context.h"

#define GLFW_INCLUDE_NONE  // the GL declarations come from glcorearb.h (gl_context.h)
#include <GLFW/glfw3.h>

#include <stdexcept>
#include <string>

namespace phd::render {
namespace {

class GlfwContext final : public GlContext {
 public:
  explicit GlfwContext(GLFWwindow* window) : window_(window) {
    if (window_ == nullptr) throw std::invalid_argument("GLFW context: no window");
    make_current();
  }
  void make_current() override { glfwMakeContextCurrent(window_); }
  void* proc_address(const char* name) override { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

 protected:
  std::string kind() const override { return "GLFW"; }

 private:
  GLFWwindow* window_;
};

}  // namespace

std::unique_ptr<GlContext> create_glfw_context(GLFWwindow* window) { return std::make_unique<GlfwContext>(window); }

}  // namespace phd::render
