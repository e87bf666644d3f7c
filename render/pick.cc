// SPDX-License-Identifier: BSD-3-Clause
#include "render/pick.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace phd::render {
namespace {

constexpr double kNone = std::numeric_limits<double>::infinity();

// Entry parameter of the ray o + t d (t >= 0) into the box [lo, hi] (slab test), or kNone.
double hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = kNone;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-300) {
      if (o[i] < lo[i] || o[i] > hi[i]) return kNone;
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a), t1 = std::min(t1, b);
    if (t0 > t1) return kNone;
  }
  return t0;
}

// Smallest t >= 0 solving |o + t d|^2 = 1 over the given coordinates (all three: sphere; x, y: cylinder).
double hit_quadric(const Eigen::Vector3d& o, const Eigen::Vector3d& d, bool xy_only) {
  const Eigen::Vector3d oo = xy_only ? Eigen::Vector3d(o.x(), o.y(), 0.0) : o;
  const Eigen::Vector3d dd = xy_only ? Eigen::Vector3d(d.x(), d.y(), 0.0) : d;
  const double a = dd.squaredNorm(), b = 2.0 * oo.dot(dd), c = oo.squaredNorm() - 1.0;
  if (a < 1e-300) return c <= 0.0 ? 0.0 : kNone;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return kNone;
  const double s = std::sqrt(disc);
  const double t_near = (-b - s) / (2.0 * a), t_far = (-b + s) / (2.0 * a);
  if (t_far < 0.0) return kNone;
  return std::max(t_near, 0.0);
}

// Entry parameter into the unit cylinder (radius 1, z in [-0.5, 0.5]): side or caps.
double hit_cylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = kNone;
  const double side = hit_quadric(o, d, true);
  if (side < kNone && std::abs(o.z() + side * d.z()) <= 0.5) best = side;
  if (std::abs(d.z()) > 1e-300) {
    for (const double zc : {-0.5, 0.5}) {
      const double t = (zc - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      if (t >= 0.0 && p.x() * p.x() + p.y() * p.y() <= 1.0) best = std::min(best, t);
    }
  }
  return best;
}

}  // namespace

Ray pixel_ray(const Camera& camera, int width, int height, double x_px, double y_px) {
  const Eigen::Matrix4d inv =
      (projection_matrix(camera, double(width) / height) * view_matrix(camera)).inverse();
  const double nx = x_px / width * 2.0 - 1.0, ny = 1.0 - y_px / height * 2.0;
  const Eigen::Vector4d near = inv * Eigen::Vector4d(nx, ny, -1.0, 1.0);
  const Eigen::Vector4d far = inv * Eigen::Vector4d(nx, ny, 1.0, 1.0);
  Ray r;
  r.origin_m = near.head<3>() / near.w();
  r.direction = (far.head<3>() / far.w() - r.origin_m).normalized();
  return r;
}

std::optional<RayHit> ray_hit(const Scene& scene, const Ray& ray) {
  std::optional<RayHit> best;
  for (std::size_t i = 0; i < scene.items.size(); ++i) {
    const DrawItem& it = scene.items[i];
    if ((it.scale.array().abs() < 1e-12).any()) continue;
    // The ray in the item's unit frame: the parameter t is the same (affine map), d is not unit.
    const Eigen::Isometry3d shape_from_world = it.world_from_shape.inverse();
    const Eigen::Vector3d inv_scale = it.scale.cwiseInverse();
    const Eigen::Vector3d o = (shape_from_world * ray.origin_m).cwiseProduct(inv_scale);
    const Eigen::Vector3d d = (shape_from_world.linear() * ray.direction).cwiseProduct(inv_scale);
    double t = kNone;
    switch (it.kind) {
      case physics::Geometry::Kind::Box: t = hit_box(o, d, Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5)); break;
      case physics::Geometry::Kind::Sphere: t = hit_quadric(o, d, false); break;
      case physics::Geometry::Kind::Cylinder: t = hit_cylinder(o, d); break;
      case physics::Geometry::Kind::Mesh:
        if (it.mesh && !it.mesh->bounds.isEmpty()) {
          t = hit_box(o, d, it.mesh->bounds.min().cast<double>(), it.mesh->bounds.max().cast<double>());
        }
        break;
    }
    if (t < kNone && (!best || t < best->distance_m)) best = RayHit{i, t, ray.origin_m + t * ray.direction};
  }
  return best;
}

std::optional<Eigen::Vector3d> ray_plane(const Ray& ray, const Eigen::Vector3d& point_m, const Eigen::Vector3d& normal) {
  const double den = ray.direction.dot(normal);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const double t = (point_m - ray.origin_m).dot(normal) / den;
  if (t < 0.0) return std::nullopt;
  return ray.origin_m + t * ray.direction;
}

}  // namespace phd::render
