// SPDX-License-Identifier: BSD-3-Clause
// The GlContext of a GLFW window (the desktop app's 3D view): the window's OpenGL 3.3 core context,
// functions loaded through glfwGetProcAddress. The window is the caller's (created with
// GLFW_CONTEXT_VERSION 3.3 and GLFW_OPENGL_CORE_PROFILE) and must outlive the context object.
// Built as its own library, phd_render_glfw, so headless users of phd_render never link GLFW.
#pragma once

#include <memory>

#include "render/gl_context.h"

struct GLFWwindow;

namespace phd::render {

// Makes the window's context current. Throws std::invalid_argument for a null window.
std::unique_ptr<GlContext> create_glfw_context(GLFWwindow* window);

}  // namespace phd::render
