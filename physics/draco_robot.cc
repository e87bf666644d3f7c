// SPDX-License-Identifier: BSD-3-Clause
#include "physics/draco_robot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "physics/errors.h"
#include "physics/kinematics.h"

namespace phd::physics::draco {

const std::array<std::string, kLegJoints>& joint_roles() {
  static const std::array<std::string, kLegJoints> roles{"hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle"};
  return roles;
}

const char* side_name(int side) { return side == kLeft ? "left" : "right"; }

namespace {

std::string role_key(int side, int role) { return std::string(side_name(side)) + "_" + joint_roles()[role]; }

const char* type_word(JointType t) {
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
    case JointType::Fixed: return "fixed";
  }
  return "?";
}

// Stage 1 of resolve_layout: names exist, the torso is the root, each leg is the five role joints in order.
void check_chains(const RobotModel& model, const LayoutSpec& spec) {
  const std::string& where = model.source_path;
  const int torso = model.require_link(spec.torso, where + ": torso link (robot.torso_link)");
  if (torso != 0) {
    throw InputError(where + ": the torso link (robot.torso_link) must be the root link, the floating base; '" +
                     spec.torso + "' hangs below '" + model.links[0].name + "'");
  }
  std::vector<int> in_layout;
  for (int side : {kLeft, kRight}) {
    for (int role = 0; role < kLegJoints; ++role) {
      const std::string& name = spec.joints[side][role];
      const Joint& joint = model.joints[model.require_joint(name, where + ": joint of the " + role_key(side, role) +
                                                                         " role (robot.joints." + role_key(side, role) + ")")];
      if (joint.type != JointType::Revolute && joint.type != JointType::Continuous) {
        throw InputError(where + ": joint '" + name + "' is " + type_word(joint.type) + ": the " + role_key(side, role) +
                         " joint (robot.joints." + role_key(side, role) + ") must be revolute (or continuous)");
      }
      in_layout.push_back(model.joint_index(name));
    }
    const std::string key = std::string("robot.") + side_name(side) + "_foot.link";
    const int foot = model.require_link(spec.feet[side].link, where + ": " + side_name(side) + " foot link (" + key + ")");
    std::vector<std::string> chain;  // movable joints from the torso down to the foot
    for (int l = foot; model.links[l].parent_joint >= 0; l = model.joints[model.links[l].parent_joint].parent_link) {
      const Joint& j = model.joints[model.links[l].parent_joint];
      if (j.moves()) chain.insert(chain.begin(), j.name);
    }
    if (chain != std::vector<std::string>(spec.joints[side].begin(), spec.joints[side].end())) {
      std::string got, want;
      for (const auto& n : chain) got += (got.empty() ? "" : ", ") + n;
      for (const auto& n : spec.joints[side]) want += (want.empty() ? "" : ", ") + n;
      throw InputError(where + ": the movable joints from '" + spec.torso + "' to the " + side_name(side) + " foot '" +
                       spec.feet[side].link + "' are [" + (got.empty() ? "none" : got) + "], not the " +
                       side_name(side) + " leg's hip_yaw, hip_roll, hip_pitch, knee, ankle [" + want +
                       "] (a biped has two legs of five revolute joints; see robot.joints)");
    }
  }
  for (int d = 0; d < model.num_dofs; ++d) {
    const int j = model.dof_joints[d];
    if (std::find(in_layout.begin(), in_layout.end(), j) == in_layout.end()) {
      throw InputError(where + ": " + type_word(model.joints[j].type) + " joint '" + model.joints[j].name +
                       "' is in neither leg: a biped for this experiment has two legs of five revolute joints "
                       "(robot.joints) and no other movable joint");
    }
  }
}

// The bounding box of a link's collision shapes, in the link frame.
Eigen::AlignedBox3d collision_bounds(const Link& link) {
  Eigen::AlignedBox3d box;
  for (const CollisionShape& c : link.collisions) {
    const Geometry& g = c.geometry;
    Eigen::AlignedBox3d local;
    switch (g.kind) {
      case Geometry::Kind::Box: local = Eigen::AlignedBox3d(-g.box_size_m / 2.0, g.box_size_m / 2.0); break;
      case Geometry::Kind::Sphere:
        local = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-g.radius_m), Eigen::Vector3d::Constant(g.radius_m));
        break;
      case Geometry::Kind::Cylinder: {
        const Eigen::Vector3d h(g.radius_m, g.radius_m, g.length_m / 2.0);
        local = Eigen::AlignedBox3d(-h, h);
        break;
      }
      case Geometry::Kind::Mesh: {
        const std::shared_ptr<const MeshData> mesh = g.mesh ? g.mesh : load_mesh(g.mesh_path);
        if (mesh->bounds.isEmpty()) continue;
        const Eigen::Vector3d a = mesh->bounds.min().cast<double>().cwiseProduct(g.mesh_scale);
        const Eigen::Vector3d b = mesh->bounds.max().cast<double>().cwiseProduct(g.mesh_scale);
        local = Eigen::AlignedBox3d(a.cwiseMin(b), a.cwiseMax(b));
        break;
      }
    }
    for (int k = 0; k < 8; ++k) {
      box.extend(c.link_from_shape * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
    }
  }
  return box;
}

// Stage 2 of resolve_layout: one foot's toe, heel and sole frame (see the header).
Foot resolve_foot(const RobotModel& model, const FootSpec& spec, int side) {
  const std::string key = std::string("robot.") + side_name(side) + "_foot";
  const std::string where = model.source_path + ": " + side_name(side) + " foot '" + spec.link + "'";
  Foot f;
  f.link = spec.link;
  Eigen::Vector3d up = spec.sole_normal.value_or(Eigen::Vector3d::Zero());
  if (!spec.toe_m || !spec.heel_m || !spec.sole_normal) {
    const Eigen::AlignedBox3d box = collision_bounds(model.links[model.link_index(spec.link)]);  // link frame
    if (box.isEmpty()) {
      throw InputError(where + " has no collision geometry to take its sole from: give " + key + ".toe_m, " + key +
                       ".heel_m and " + key + ".sole_normal");
    }
    const Eigen::Vector3d size = box.sizes();
    int thin = 0, along = 0;
    if (spec.sole_normal) {
      up.cwiseAbs().maxCoeff(&thin);
    } else {
      // The thinnest axis; between equally thin ones, the one whose far face is farthest from the link origin.
      auto reach = [&](int k) { return std::max(-box.min()[k], box.max()[k]); };
      size.minCoeff(&thin);
      for (int k = 0; k < 3; ++k) {
        if (k != thin && size[k] <= size[thin] * (1.0 + 1e-9) && reach(k) > reach(thin)) thin = k;
      }
      // The sole: the face farther from the link origin (the ankle axis).
      const double lo = -box.min()[thin], hi = box.max()[thin];
      if (lo == hi) {
        throw InputError(where + ": its collision bounds are centred on the ankle along their thinnest axis, so "
                         "the sole is not clear: give " + key + ".sole_normal");
      }
      up = Eigen::Vector3d::Unit(thin) * (lo > hi ? 1.0 : -1.0);
    }
    double longest = -1.0;
    for (int k = 0; k < 3; ++k) {
      if (k != thin && size[k] > longest) longest = size[k], along = k;
    }
    Eigen::Vector3d centre = box.center();
    centre[thin] = up[thin] > 0.0 ? box.min()[thin] : box.max()[thin];
    Eigen::Vector3d front = centre, back = centre;
    front[along] = box.max()[along];
    back[along] = box.min()[along];
    const Link& link = model.links[model.link_index(spec.link)];
    if (link.collisions.size() >= 2 && std::all_of(link.collisions.begin(), link.collisions.end(), [](const auto& c) {
          return c.geometry.kind == Geometry::Kind::Sphere;
        })) {
      // Spheres (point feet in a row): the lowest points of the two outermost along the foot.
      auto lowest = [&](const CollisionShape& c) {
        return Eigen::Vector3d(c.link_from_shape.translation() - c.geometry.radius_m * up);
      };
      auto along_of = [&](const CollisionShape& c) { return c.link_from_shape.translation()[along]; };
      const auto [lo, hi] = std::minmax_element(link.collisions.begin(), link.collisions.end(),
                                                [&](const auto& a, const auto& b) { return along_of(a) < along_of(b); });
      front = lowest(*hi);
      back = lowest(*lo);
    }
    const bool front_is_toe = std::abs(box.max()[along]) >= std::abs(box.min()[along]);
    f.toe_m = spec.toe_m.value_or(front_is_toe ? front : back);
    f.heel_m = spec.heel_m.value_or(front_is_toe ? back : front);
  } else {
    f.toe_m = *spec.toe_m;
    f.heel_m = *spec.heel_m;
  }
  if (!(up.norm() > 0.0) || !up.allFinite()) throw InputError(where + ": " + key + ".sole_normal must be a non-zero vector");
  const Eigen::Vector3d z = up / up.norm();
  const Eigen::Vector3d line = f.toe_m - f.heel_m;
  const Eigen::Vector3d x_raw = line - line.dot(z) * z;
  if (!(x_raw.norm() > 1e-3 * std::max(line.norm(), 1e-9))) {
    throw InputError(where + ": the toe and heel (" + key + ".toe_m, heel_m) must be apart along the sole, not " +
                     "along its normal");
  }
  Eigen::Matrix3d r;
  r.col(0) = x_raw / x_raw.norm();
  r.col(2) = z;
  r.col(1) = z.cross(r.col(0));
  f.link_from_sole.linear() = r;
  f.link_from_sole.translation() = (f.toe_m + f.heel_m) / 2.0;
  return f;
}

int dof_of(const RobotModel& model, const std::string& joint) { return model.joints[model.joint_index(joint)].dof_index; }

// The sole's world rotation error for root = identity (rotation vector, world frame).
Eigen::Vector3d sole_error(const RobotModel& model, const Layout& layout, int side, const Eigen::VectorXd& q,
                           std::vector<Eigen::Isometry3d>& poses) {
  forward_kinematics(model, Eigen::Isometry3d::Identity(), q, poses);
  const Foot& f = layout.feet[side];
  const Eigen::Matrix3d r = (poses[model.link_index(f.link)] * f.link_from_sole).linear();
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

// Hip yaw, hip roll and ankle of one leg by Newton steps so that its sole is level and yawed as the torso.
void flatten_foot(const RobotModel& model, const Layout& layout, int side, Eigen::VectorXd& q) {
  constexpr int kSolved[3] = {0, 1, 4};  // hip_yaw, hip_roll, ankle
  std::vector<Eigen::Isometry3d> poses;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector3d e = sole_error(model, layout, side, q, poses);
    if (e.norm() < 1e-12) return;
    Eigen::Matrix3d jac;
    for (int c = 0; c < 3; ++c) {
      const int j = model.joint_index(layout.joints[side][kSolved[c]]);
      const Eigen::Isometry3d world_from_joint = poses[model.joints[j].parent_link] * model.joints[j].parent_from_joint;
      jac.col(c) = world_from_joint.linear() * model.joints[j].axis;
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(jac);
    if (lu.rank() < 3) {
      throw InputError(model.source_path + ": the " + side_name(side) +
                       " leg's hip yaw, hip roll and ankle axes cannot level its foot (they are not independent)");
    }
    Eigen::Vector3d step = lu.solve(-e);
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > 0.5) step *= 0.5 / largest;  // rad: stay in Newton's basin
    for (int c = 0; c < 3; ++c) q[dof_of(model, layout.joints[side][kSolved[c]])] += step[c];
  }
  throw InputError(model.source_path + ": no hip yaw, hip roll and ankle of the " + side_name(side) +
                   " leg make its sole level (robot.joints, the sole of robot." + side_name(side) + "_foot)");
}

// Both legs at (0, 0, hip_pitch, knee, -(hip_pitch + knee)), then flat feet by flatten_foot.
Eigen::VectorXd stance(const RobotModel& model, const Layout& layout, double hip_pitch, double knee) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_dofs);
  for (int side : {kLeft, kRight}) {
    const double values[kLegJoints] = {0.0, 0.0, hip_pitch, knee, -(hip_pitch + knee)};
    for (int k = 0; k < kLegJoints; ++k) q[dof_of(model, layout.joints[side][k])] = values[k];
    flatten_foot(model, layout, side, q);
  }
  return q;
}

// Every leg joint inside its limits (revolute angles moved by 2 pi into them where that fits).
void check_limits(const RobotModel& model, const Layout& layout, double knee, Eigen::VectorXd& q) {
  for (int side : {kLeft, kRight}) {
    for (int role = 0; role < kLegJoints; ++role) {
      const Joint& j = model.joints[model.joint_index(layout.joints[side][role])];
      if (!j.has_position_limits) continue;
      double& v = q[j.dof_index];
      for (double turn : {0.0, 2.0 * M_PI, -2.0 * M_PI}) {
        if (v + turn >= j.lower && v + turn <= j.upper) {
          v += turn;
          break;
        }
      }
      if (v < j.lower || v > j.upper) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "the nominal stance at robot.knee_rad = %g puts joint '%s' (%s) at %.4f rad, "
                      "outside its limits [%.4g, %.4g]", knee, j.name.c_str(), role_key(side, role).c_str(), v, j.lower,
                      j.upper);
        throw InputError(model.source_path + ": " + buf + " (flat feet, COM over the feet): try another robot.knee_rad");
      }
    }
  }
}

}  // namespace

Layout resolve_layout(const RobotModel& model, const LayoutSpec& spec) {
  check_chains(model, spec);
  Layout l;
  l.joints = spec.joints;
  l.torso = spec.torso;
  l.armature_kgm2 = spec.armature_kgm2;
  for (int side : {kLeft, kRight}) l.feet[side] = resolve_foot(model, spec.feet[side], side);
  return l;
}

const Layout& shipped_layout() {
  static const Layout layout = [] {
    const LayoutSpec spec;
    Layout l;
    l.joints = spec.joints;
    l.torso = spec.torso;
    l.armature_kgm2 = spec.armature_kgm2;
    for (int side : {kLeft, kRight}) {
      Foot& f = l.feet[side];
      f.link = spec.feet[side].link;
      f.toe_m = *spec.feet[side].toe_m;
      f.heel_m = *spec.feet[side].heel_m;
      f.link_from_sole.translation() = (f.toe_m + f.heel_m) / 2.0;
    }
    return l;
  }();
  return layout;
}

std::shared_ptr<const RobotModel> load(const std::string& urdf_path, const LayoutSpec& spec, bool load_meshes,
                                       const UrdfLoadOptions& options) {
  UrdfLoadOptions opt = options;
  opt.load_meshes = load_meshes;
  auto model = std::make_shared<RobotModel>(load_urdf(urdf_path, opt));
  resolve_layout(*model, spec);
  return model;
}

std::shared_ptr<const RobotModel> load(const std::string& urdf_path, bool load_meshes) {
  return load(urdf_path, LayoutSpec{}, load_meshes);
}

std::vector<std::string> leg_joint_names(const std::string& side, const Layout& layout) {
  const auto& names = layout.joints[side == "r" ? kRight : kLeft];
  return {names.begin(), names.end()};
}

std::vector<int> role_of_dof(const RobotModel& model, const Layout& layout) {
  std::vector<int> role(model.num_dofs, -1);
  for (int side : {kLeft, kRight}) {
    for (int k = 0; k < kLegJoints; ++k) {
      const int j = model.joint_index(layout.joints[side][k]);
      if (j >= 0 && model.joints[j].dof_index >= 0) role[model.joints[j].dof_index] = k;
    }
  }
  for (int d = 0; d < model.num_dofs; ++d) {
    if (role[d] < 0) {
      throw InputError(model.source_path + ": joint '" + model.joints[model.dof_joints[d]].name + "' is not a leg joint");
    }
  }
  return role;
}

std::vector<double> armature_kgm2(const RobotModel& model, const Layout& layout) {
  const std::vector<int> role = role_of_dof(model, layout);
  std::vector<double> a(model.num_dofs);
  for (int d = 0; d < model.num_dofs; ++d) a[d] = layout.armature_kgm2[role[d]];
  return a;
}

Eigen::Vector3d com_over_feet(const RobotModel& model, const Eigen::VectorXd& q, const Layout& layout) {
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(model, standing_root_pose(model, q, 0.0, layout), q, poses);
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (size_t l = 0; l < model.links.size(); ++l) {
    com += model.links[l].inertial.mass_kg * (poses[l] * model.links[l].inertial.link_from_com.translation());
  }
  return com / model.total_mass_kg();
}

namespace {

// The stance of nominal_joint_positions without the limit check.
Eigen::VectorXd balanced_stance(const RobotModel& model, double knee, const Layout& layout) {
  // Bisection on the hip pitch: the COM's x over the feet is monotonic in it between 0 and -knee (the
  // thigh leaning forward as the shank leans back); a hip pitch axis pointing the other way brackets [0, knee].
  auto com_x = [&](double p) { return com_over_feet(model, stance(model, layout, p, knee), layout).x(); };
  double lo = -knee, hi = 0.0;
  double f_lo = com_x(lo);
  if (!(f_lo * com_x(hi) < 0.0)) {
    lo = knee;
    f_lo = com_x(lo);
    if (!(f_lo * com_x(hi) < 0.0)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", knee);
      throw InputError(model.source_path + ": no hip pitch puts the COM over the feet at robot.knee_rad = " + buf);
    }
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double f = com_x(mid);
    if ((f < 0.0) == (f_lo < 0.0)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return stance(model, layout, 0.5 * (lo + hi), knee);
}

}  // namespace

Eigen::VectorXd nominal_joint_positions(const RobotModel& model, double knee, const Layout& layout) {
  Eigen::VectorXd q = balanced_stance(model, knee, layout);
  check_limits(model, layout, knee, q);
  return q;
}

double knee_for_torso_height(const RobotModel& model, double torso_height_m, const Layout& layout) {
  auto height = [&](double knee) {
    return standing_root_pose(model, balanced_stance(model, knee, layout), 0.0, layout).translation().z();
  };
  double lo = kKneeRange_rad[0], hi = kKneeRange_rad[1];
  const double h_lo = height(lo), h_hi = height(hi);  // the torso sinks as the knee bends
  if (!(torso_height_m <= h_lo && torso_height_m >= h_hi)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  ": robot.torso_height_m = %g m is out of the stance's reach: %.4f m (knee %g rad) to %.4f m (knee %g rad)",
                  torso_height_m, h_hi, hi, h_lo, lo);
    throw InputError(model.source_path + buf);
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (height(mid) > torso_height_m) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

std::vector<ContactPointSpec> contact_points(const Layout& layout) {
  const Foot& l = layout.feet[kLeft];
  const Foot& r = layout.feet[kRight];
  return {{"left_toe", l.link, l.toe_m}, {"left_heel", l.link, l.heel_m},
          {"right_toe", r.link, r.toe_m}, {"right_heel", r.link, r.heel_m}};
}

std::vector<TaskFrameSpec> task_frames(const Layout& layout) {
  return {{"torso", layout.torso, Eigen::Isometry3d::Identity()},
          {"left_foot", layout.feet[kLeft].link, layout.feet[kLeft].link_from_sole},
          {"right_foot", layout.feet[kRight].link, layout.feet[kRight].link_from_sole}};
}

Eigen::Isometry3d standing_root_pose(const RobotModel& model, const Eigen::VectorXd& q, double clearance_m,
                                     const Layout& layout) {
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(model, Eigen::Isometry3d::Identity(), q, poses);
  double z_min = std::numeric_limits<double>::infinity();
  for (const auto& c : contact_points(layout)) {
    z_min = std::min(z_min, (poses[model.link_index(c.link)] * c.position_link_m).z());
  }
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  for (const auto& f : task_frames(layout)) {
    if (f.name == "torso") continue;
    mid += 0.5 * (poses[model.link_index(f.link)] * f.link_from_frame).translation();
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(-mid.x(), -mid.y(), clearance_m - z_min);
  return t;
}

ControlModelOptions control_model_options(const RobotModel& model, const Layout& layout) {
  ControlModelOptions o;
  o.armature_kgm2 = armature_kgm2(model, layout);
  o.armature_model = ArmatureModel::ChildLinkInertia;
  o.frames = task_frames(layout);
  o.contacts = contact_points(layout);
  return o;
}

BodyOptions body_options(const RobotModel& model, const Eigen::Isometry3d& world_from_root, const Layout& layout) {
  BodyOptions o;
  o.fixed_base = false;
  o.world_from_root = world_from_root;
  o.collisions = true;
  o.self_collision = false;
  o.joint_limits = true;
  o.armature_kgm2 = armature_kgm2(model, layout);
  return o;
}

}  // namespace phd::physics::draco
