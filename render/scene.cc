#include "render/scene.h"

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
