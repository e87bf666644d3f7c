// SPDX-License-Identifier: BSD-3-Clause
#include "render/scene.h"

#include <cmath>
#include <stdexcept>

namespace phd::render {

void add_robot(Scene& scene, const physics::RobotModel& model, const std::vector<Eigen::Isometry3d>& link_poses) {
  if (link_poses.size() != model.links.size()) throw std::invalid_argument("add_robot: one pose per link expected");
  for (size_t l = 0; l < model.links.size(); ++l) {
    for (const physics::VisualShape& v : model.links[l].visuals) {
      DrawItem item;
      item.kind = v.geometry.kind;
      item.world_from_shape = link_poses[l] * v.link_from_shape;
      item.rgba = v.rgba;
      item.link = static_cast<int>(l);
      switch (v.geometry.kind) {
        case physics::Geometry::Kind::Box: item.scale = v.geometry.box_size_m; break;
        case physics::Geometry::Kind::Sphere: item.scale.setConstant(v.geometry.radius_m); break;
        case physics::Geometry::Kind::Cylinder:
          item.scale = Eigen::Vector3d(v.geometry.radius_m, v.geometry.radius_m, v.geometry.length_m);
          break;
        case physics::Geometry::Kind::Mesh:
          item.scale = v.geometry.mesh_scale;
          item.mesh = v.geometry.mesh;
          item.use_mesh_colors = !v.has_color;
          break;
      }
      scene.items.push_back(std::move(item));
    }
  }
}

Eigen::Isometry3d stand_on_ground(const physics::RobotModel& model) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  if (model.links.empty()) return out;
  Scene s;
  std::vector<Eigen::Isometry3d> poses(model.links.size(), Eigen::Isometry3d::Identity());
  add_robot(s, model, poses);
  std::erase_if(s.items, [](const DrawItem& it) { return it.link != 0; });
  const Eigen::AlignedBox3d box = scene_bounds(s);
  if (!box.isEmpty()) out.translation().z() = -box.min().z();
  return out;
}

Eigen::AlignedBox3d scene_bounds(const Scene& scene) {
  Eigen::AlignedBox3d box;
  for (const DrawItem& it : scene.items) {
    Eigen::AlignedBox3d local;
    switch (it.kind) {
      case physics::Geometry::Kind::Box: local = {Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5)}; break;
      case physics::Geometry::Kind::Sphere: local = {Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0)}; break;
      case physics::Geometry::Kind::Cylinder:
        local = {Eigen::Vector3d(-1, -1, -0.5), Eigen::Vector3d(1, 1, 0.5)};
        break;
      case physics::Geometry::Kind::Mesh:
        if (!it.mesh || it.mesh->bounds.isEmpty()) continue;
        local = {it.mesh->bounds.min().cast<double>(), it.mesh->bounds.max().cast<double>()};
        break;
    }
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner = local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      box.extend(it.world_from_shape * Eigen::Vector3d(corner.cwiseProduct(it.scale)));
    }
  }
  for (const Marker& m : scene.markers) {
    box.extend(m.position_m + Eigen::Vector3d::Constant(m.radius_m));
    box.extend(m.position_m - Eigen::Vector3d::Constant(m.radius_m));
  }
  return box;
}

}  // namespace phd::render

namespace phd::render {

Camera CameraRig::at(double t_s, const std::vector<Eigen::Isometry3d>& link_poses) const {
  Camera c = base;
  switch (mode) {
    case Mode::Fixed: break;
    case Mode::Orbit: {
      const double a = orbit_period_s > 0.0 ? 2.0 * M_PI * t_s / orbit_period_s : 0.0;
      const Eigen::Vector3d off = base.eye_m - base.target_m;
      c.eye_m = base.target_m + Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * off;
      break;
    }
    case Mode::Track: {
      if (track_link < 0 || track_link >= static_cast<int>(link_poses.size())) {
        throw std::invalid_argument("CameraRig: track_link out of range");
      }
      const Eigen::Vector3d target = link_poses[track_link].translation() + base.target_m;
      c.eye_m = target + (base.eye_m - base.target_m);
      c.target_m = target;
      break;
    }
  }
  return c;
}

Eigen::Matrix4d view_matrix(const Camera& c) {
  const Eigen::Vector3d f = (c.target_m - c.eye_m).normalized();
  const Eigen::Vector3d s = f.cross(c.up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(c.eye_m);
  m(1, 3) = -u.dot(c.eye_m);
  m(2, 3) = f.dot(c.eye_m);
  return m;
}

Eigen::Matrix4d projection_matrix(const Camera& c, double aspect) {
  const double t = 1.0 / std::tan(c.fov_y_deg * M_PI / 360.0);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (c.far_m + c.near_m) / (c.near_m - c.far_m);
  p(2, 3) = 2.0 * c.far_m * c.near_m / (c.near_m - c.far_m);
  p(3, 2) = -1.0;
  return p;
}

Eigen::Vector3d project_to_pixel(const Camera& camera, int width, int height, const Eigen::Vector3d& world) {
  const Eigen::Vector4d clip =
      projection_matrix(camera, double(width) / height) * view_matrix(camera) * world.homogeneous();
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  return {(ndc.x() * 0.5 + 0.5) * width, (0.5 - ndc.y() * 0.5) * height, ndc.z()};
}

}  // namespace phd::render
