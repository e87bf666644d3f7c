// SPDX-License-Identifier: BSD-3-Clause
// Immutable robot model: links, joints, inertials, visual and collision geometry, read once from URDF.
//
// Ordering invariant (relied upon by World, kinematics and the renderer):
//   links[0] is the root; links are in depth-first order from it;
//   joints[j] is the parent joint of links[j + 1], so joints.size() == links.size() - 1,
//   and joints[j].parent_link < j + 1.
// Frames: every link has its URDF frame; joints[j].parent_from_joint places the joint frame (== child
// link frame at q = 0) in the parent link frame. Lengths in m, angles in rad, masses in kg.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace phd::physics {

// A triangle mesh read through assimp, in the mesh file's own units (scale applied by Geometry).
struct MeshData {
  struct Part {
    std::vector<Eigen::Vector3f> positions;   // [n] vertex positions
    std::vector<Eigen::Vector3f> normals;     // [n] unit normals
    std::vector<unsigned> indices;            // [3 * triangles]
    Eigen::Vector4f diffuse_rgba{0.7f, 0.7f, 0.7f, 1.0f};
    bool has_material_color = false;          // true when the file gave the part a diffuse colour
  };
  std::string path;                           // resolved file path
  std::vector<Part> parts;
  Eigen::AlignedBox3f bounds;                 // of all parts
};

struct Geometry {
  enum class Kind { Box, Cylinder, Sphere, Mesh };
  Kind kind = Kind::Box;
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();  // full extents (Box)
  double radius_m = 0.0;                                  // Cylinder, Sphere
  double length_m = 0.0;                                  // Cylinder, along its local z
  std::string mesh_path;                                  // resolved path (Mesh)
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();   // (Mesh)
  std::shared_ptr<const MeshData> mesh;                   // loaded mesh (Mesh), null if loading was skipped
};

struct VisualShape {
  Geometry geometry;
  Eigen::Isometry3d link_from_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector4d rgba{0.7, 0.7, 0.7, 1.0};
  bool has_color = false;      // true when the URDF gave a material colour
  std::string material_name;
};

struct CollisionShape {
  Geometry geometry;
  Eigen::Isometry3d link_from_shape = Eigen::Isometry3d::Identity();
};

struct Inertial {
  double mass_kg = 0.0;
  Eigen::Isometry3d link_from_com = Eigen::Isometry3d::Identity();  // URDF <inertial><origin>
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();           // about the COM, in the com frame
};

struct Link {
  std::string name;
  Inertial inertial;
  std::vector<VisualShape> visuals;
  std::vector<CollisionShape> collisions;
  int parent_joint = -1;            // index into joints, -1 for the root
  std::vector<int> child_joints;
};

enum class JointType { Revolute, Continuous, Prismatic, Fixed };

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d parent_from_joint = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the joint frame
  bool has_position_limits = false;                 // revolute and prismatic with <limit>
  double lower = 0.0, upper = 0.0;                  // rad or m
  double effort_limit = 0.0;                        // N m or N (0: none given)
  double velocity_limit = 0.0;                      // rad/s or m/s (0: none given)
  double damping = 0.0;                             // N m s/rad or N s/m, from <dynamics>
  double friction = 0.0;                            // N m or N, from <dynamics>
  int dof_index = -1;                               // index into q for moving joints, -1 for fixed
  // <mimic>: q = multiplier * q(mimic_joint) + offset (rad or m); mimic_joint empty when the joint is free.
  // A chain of mimics is composed: mimic_joint is its first master, one that no <mimic> drives.
  std::string mimic_joint;
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
  bool moves() const { return type != JointType::Fixed; }
};

struct RobotModel {
  std::string name;
  std::string source_path;          // the URDF file
  std::vector<Link> links;
  std::vector<Joint> joints;
  int num_dofs = 0;                 // moving joints (floating-base DoFs not included)
  std::vector<int> dof_joints;      // [num_dofs] joint index of each DoF
  std::vector<std::string> warnings;  // one line each (e.g. an undefined material, a repaired inertia)

  int link_index(const std::string& name) const;   // -1 when absent
  int joint_index(const std::string& name) const;  // -1 when absent
  // Like the above, but throw InputError("<what>: robot '<name>' has no link '<x>'; it has: ...").
  int require_link(const std::string& name, const std::string& what) const;
  int require_joint(const std::string& name, const std::string& what) const;
  double total_mass_kg() const;
};

struct UrdfLoadOptions {
  // Link mass overrides [kg]. The link's inertia tensor is scaled by the same factor (same shape,
  // same density distribution), e.g. to set the rod's tip mass from an experiment file.
  std::map<std::string, double> link_mass_kg;
  bool load_meshes = true;          // false: keep mesh paths, skip assimp (checks existence still)
  // With load_meshes false: every mesh file (visual and collision) is still parsed by load_mesh, as a
  // drawn scene reads it, and dropped at once (one in memory at a time), so a file that is no mesh is
  // refused when a run starts, not only when it is drawn. Each file (path, size, modification time) is
  // parsed once per process; a file that fails is parsed again next time.
  bool validate_meshes = false;
  // true: the root link and the links welded to it by fixed joints are never simulated (a fixed-base
  // rig), so their <inertial> is not validated (published models put placeholders on a `world` root).
  // false (a floating base): every link is simulated and validated.
  bool fixed_base = false;
  // true: an unphysical inertia tensor of a simulated link is replaced by the nearest physical one
  // (eigenvalues clamped to >= 0 and to the triangle inequality), with a warning per link; false: refused,
  // the message naming repair_key (the experiment key that sets repair_inertia; empty: none).
  bool repair_inertia = false;
  std::string repair_key;
  // Folders searched for package://<name>/... before $PHDLAB_PACKAGE_PATH, $ROS_PACKAGE_PATH and the
  // URDF's ancestors (each entry: a package folder, or a folder holding package folders).
  std::vector<std::string> package_path;
  // Folders tried, in order, for a relative mesh path not found beside the URDF (the experiment file's
  // folder, the data root).
  std::vector<std::string> data_roots;
};

// Reads a URDF through urdfdom and its meshes through assimp. Throws phd::InputError with a one-line
// message naming the file and the element when the file is missing or malformed, a mesh cannot be read,
// a mass is negative, an inertia is not positive definite, or a joint type is unsupported. Warnings go
// to model.warnings and, once per process and text, to stderr.
RobotModel load_urdf(const std::string& path, const UrdfLoadOptions& options = {});

// Reads a mesh file (STL, OBJ, COLLADA and other formats assimp knows). Throws phd::InputError.
// Collada files are in the frame their <up_axis> names is z (as rviz, Gazebo and DART draw them, not
// assimp's Y-up); <unit meter> scales them to metres. Zero or missing normals are computed; a Git LFS
// pointer in place of the mesh is said to be one.
std::shared_ptr<const MeshData> load_mesh(const std::string& path);

// The where-looked list and result of resolving a URDF mesh reference (package://, file://, relative).
struct MeshLookup {
  std::string path;                  // the file found, empty when none
  std::vector<std::string> tried;    // every candidate looked at, in order
};
MeshLookup resolve_mesh_path(const std::string& urdf_path, const std::string& filename,
                             const UrdfLoadOptions& options = {});

// The nearest physical inertia tensor: eigenvalues clamped to >= 0 and each to <= the sum of the other
// two (the triangle inequality of principal moments), same principal axes [kg m^2].
Eigen::Matrix3d nearest_physical_inertia(const Eigen::Matrix3d& inertia_kgm2);

}  // namespace phd::physics
