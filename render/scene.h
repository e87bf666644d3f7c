// SPDX-License-Identifier: BSD-3-Clause
// Scene description: what to draw, built from a robot model and its link poses. Pure data, no GL, so
// it is testable without a context; the renderer (OSMesa or a window) draws a Scene as given.
//
//   Scene scene;
//   add_robot(scene, model, link_poses);          // URDF visuals at their world poses
//   scene.markers.push_back({...});                // e.g. the centre of mass, as a ball
//   scene.arrows.push_back({...});                 // applied disturbances (chirp torque, pushes)
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "physics/robot_model.h"

namespace phd::render {

// One drawable: a unit primitive or a mesh, placed by world_from_shape and scaled per axis.
//   Box: unit cube [-0.5, 0.5]^3 scaled to the box size.  Cylinder: radius 1, length 1 along z.
//   Sphere: radius 1.  Mesh: the mesh in its file units, scaled by the URDF scale.
struct DrawItem {
  physics::Geometry::Kind kind = physics::Geometry::Kind::Box;
  Eigen::Isometry3d world_from_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector4d rgba{0.7, 0.7, 0.7, 1.0};
  bool use_mesh_colors = false;                 // mesh parts keep their own material colours
  std::shared_ptr<const physics::MeshData> mesh;  // Mesh only
  int link = -1;                                // source link index, -1 when not from a robot
};

struct Marker {                                 // a ball, e.g. the centre of mass (Fig. 9)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double radius_m = 0.03;
  Eigen::Vector4d rgba{0.1, 0.3, 1.0, 1.0};
};

struct Arrow {                                  // a disturbance: force or torque, drawn from tail to tip
  Eigen::Vector3d tail_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d vector_m = Eigen::Vector3d::UnitZ();  // already scaled to a length in metres
  double shaft_radius_m = 0.008;
  Eigen::Vector4d rgba{0.9, 0.1, 0.1, 1.0};
};

struct Camera {
  Eigen::Vector3d eye_m{1.5, -1.5, 1.0};
  Eigen::Vector3d target_m{0.0, 0.0, 0.3};
  Eigen::Vector3d up{0.0, 0.0, 1.0};
  double fov_y_deg = 45.0;
  double near_m = 0.02, far_m = 50.0;
};

struct Scene {
  std::vector<DrawItem> items;
  std::vector<Marker> markers;
  std::vector<Arrow> arrows;
  Camera camera;
  bool ground = true;                           // ground plane z = 0 with a grid
  double ground_half_size_m = 3.0;
  double grid_spacing_m = 0.25;
  Eigen::Vector3d light_direction{-0.4, 0.3, -1.0};  // direction the light travels, world frame
  Eigen::Vector4d background_rgba{0.92, 0.94, 0.97, 1.0};
};

// How the camera moves with time (set in the experiment file, [render.camera]):
//   Fixed: `base` as given.  Orbit: the eye circles `base.target_m` about the vertical axis, one turn per
//   orbit_period_s, keeping its height and horizontal distance.  Track: the target follows the origin
//   of link `track_link` (plus base.target_m as an offset in world axes) and the eye keeps its offset
//   from the target.
struct CameraRig {
  enum class Mode { Fixed, Orbit, Track };
  Mode mode = Mode::Fixed;
  Camera base;
  double orbit_period_s = 20.0;
  int track_link = -1;
  Camera at(double t_s, const std::vector<Eigen::Isometry3d>& link_poses) const;
};

// OpenGL-convention matrices (right-handed view, clip z in [-1, 1]).
Eigen::Matrix4d view_matrix(const Camera& camera);
Eigen::Matrix4d projection_matrix(const Camera& camera, double aspect);
// Pixel position (x right, y down, origin top-left) of a world point in a width x height image;
// z: depth in clip space (outside [-1, 1] means clipped). For tests and picking.
Eigen::Vector3d project_to_pixel(const Camera& camera, int width, int height, const Eigen::Vector3d& world);

// Appends the URDF visuals of every link at world_from_link[l]. link_poses: [model.links.size()].
void add_robot(Scene& scene, const physics::RobotModel& model, const std::vector<Eigen::Isometry3d>& link_poses);

// world_from_root that stands a fixed-base robot on the ground: its root link's lowest visual point at
// z = 0 (identity if the root has no visuals). For rigs like the rod's pedestal.
Eigen::Isometry3d stand_on_ground(const physics::RobotModel& model);

// Axis-aligned bounds of all items (meshes by their bounds, primitives by their extents); empty if none.
Eigen::AlignedBox3d scene_bounds(const Scene& scene);

}  // namespace phd::render
