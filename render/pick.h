// SPDX-License-Identifier: BSD-3-Clause
// Picking: the ray under a pixel and the nearest drawable it meets (for the desktop app's mouse
// perturbation). Primitives are hit exactly in their unit frames (box, sphere, cylinder of scene.h);
// a mesh by its bounding box.
//
//   const render::Ray ray = render::pixel_ray(camera, w, h, mouse_x, mouse_y);
//   if (auto hit = render::ray_hit(scene, ray)) scene.items[hit->item].link ...
#pragma once

#include <cstddef>
#include <optional>

#include "render/scene.h"

namespace phd::render {

struct Ray {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // unit
};

// The ray from the camera's eye through pixel (x_px, y_px) (x right, y down, origin top-left) of a
// width x height view: the inverse of project_to_pixel.
Ray pixel_ray(const Camera& camera, int width, int height, double x_px, double y_px);

struct RayHit {
  std::size_t item = 0;          // index into scene.items
  double distance_m = 0.0;       // along the ray
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
};

// The nearest item the ray meets in front of its origin, or none.
std::optional<RayHit> ray_hit(const Scene& scene, const Ray& ray);

// Where the ray crosses the plane through `point_m` with normal `normal` (none when parallel or behind).
std::optional<Eigen::Vector3d> ray_plane(const Ray& ray, const Eigen::Vector3d& point_m, const Eigen::Vector3d& normal);

}  // namespace phd::render
