// SPDX-License-Identifier: BSD-3-Clause
#include "physics/mjcf.h"

#include <cstring>
#include <sstream>
#include <stdexcept>

#include "physics/errors.h"

namespace phd::physics {
namespace {

std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(17);
  s << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}

std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  std::ostringstream s;
  s.precision(17);
  s << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return s.str();
}

// name, or name + "_urdf" (+ "_" until no item of `items` has it) when name is reserved.
template <class Items>
std::string unreserved(const std::string& name, const char* reserved, const Items& items) {
  if (name != reserved) return name;
  std::string n = name + "_urdf";
  auto taken = [&](const std::string& c) {
    for (const auto& it : items) {
      if (it.name == c) return true;
    }
    return false;
  };
  while (taken(n)) n += "_";
  return n;
}

void write_body(const RobotModel& m, const MjcfSpec& o, int link, const Eigen::Isometry3d& parent_from_body,
                int depth, std::ostringstream& x) {
  const Link& l = m.links[link];
  const std::string ind(2 * depth, ' ');
  x << ind << "<body name=\"" << mjcf_body_name(m, link) << "\" pos=\"" << vec(parent_from_body.translation()) << "\" quat=\""
    << quat(parent_from_body.linear()) << "\">\n";
  if (link == 0) {
    x << ind << "  <freejoint name=\"root\"/>\n";
  } else {
    const Joint& j = m.joints[l.parent_joint];
    if (j.moves()) {
      const double a = o.joint_armature_kgm2.empty() ? 0.0 : o.joint_armature_kgm2[j.dof_index];
      x << ind << "  <joint name=\"" << mjcf_joint_name(m, l.parent_joint) << "\" type=\"" << (j.type == JointType::Prismatic ? "slide" : "hinge")
        << "\" axis=\"" << vec(j.axis) << "\" armature=\"" << a << "\" damping=\"" << (o.joint_damping ? j.damping : 0.0)
        << "\" limited=\"false\"/>\n";
    }
  }
  if (l.inertial.mass_kg > 0.0) {
    // Full tensor about the COM in the body frame.
    const Eigen::Matrix3d R = l.inertial.link_from_com.linear();
    const Eigen::Matrix3d I = R * l.inertial.inertia_kgm2 * R.transpose();
    std::ostringstream fi;
    fi.precision(17);
    fi << I(0, 0) << ' ' << I(1, 1) << ' ' << I(2, 2) << ' ' << I(0, 1) << ' ' << I(0, 2) << ' ' << I(1, 2);
    x << ind << "  <inertial pos=\"" << vec(l.inertial.link_from_com.translation()) << "\" mass=\""
      << l.inertial.mass_kg << "\" fullinertia=\"" << fi.str() << "\"/>\n";
  }
  for (const MjcfSite& site : o.sites) {
    if (site.link != link) continue;
    x << ind << "  <site name=\"" << site.name << "\" pos=\"" << vec(site.link_from_site.translation()) << "\" quat=\""
      << quat(site.link_from_site.linear()) << "\"/>\n";
  }
  for (const CollisionShape& c : l.collisions) {
    if (!o.colliders) break;
    const Geometry& g = c.geometry;
    std::string type, size;
    switch (g.kind) {
      case Geometry::Kind::Sphere: type = "sphere"; size = std::to_string(g.radius_m); break;
      case Geometry::Kind::Box: type = "box"; size = vec(g.box_size_m / 2.0); break;
      case Geometry::Kind::Cylinder:
        type = "cylinder";
        size = std::to_string(g.radius_m) + " " + std::to_string(g.length_m / 2.0);
        break;
      case Geometry::Kind::Mesh: continue;  // not needed for the feet; mesh colliders are skipped
    }
    x << ind << "  <geom type=\"" << type << "\" size=\"" << size << "\" pos=\"" << vec(c.link_from_shape.translation())
      << "\" quat=\"" << quat(c.link_from_shape.linear()) << "\" contype=\"1\" conaffinity=\"0\" mass=\"0\"/>\n";
  }
  for (int cj : l.child_joints) {
    const Joint& j = m.joints[cj];
    write_body(m, o, j.child_link, j.parent_from_joint, depth + 1, x);
  }
  x << ind << "</body>\n";
}

}  // namespace

std::string mjcf_body_name(const RobotModel& model, int link) {
  return unreserved(model.links.at(link).name, "world", model.links);
}

std::string mjcf_joint_name(const RobotModel& model, int joint) {
  return unreserved(model.joints.at(joint).name, "root", model.joints);
}

std::string write_mjcf(const RobotModel& model, const MjcfSpec& o) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"" << model.name << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << o.dt_s << "\" gravity=\"" << vec(o.gravity_mps2) << "\" integrator=\"Euler\"/>\n";
  if (o.colliders) x << "  <default><geom friction=\"" << o.ground_friction << " 0.005 0.0001\"/></default>\n";
  x << "  <worldbody>\n";
  if (o.colliders) x << "    <geom name=\"ground\" type=\"plane\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\"/>\n";
  std::ostringstream body;
  write_body(model, o, 0, Eigen::Isometry3d::Identity(), 2, body);
  x << body.str() << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

mjModel* compile_mjcf(const std::string& xml, const std::string& source_path) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "phd_model.xml";
  if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo: cannot create the in-memory MJCF file");
  }
  const int idx = mj_findFileVFS(&vfs, name);
  std::memcpy(vfs.filedata[idx], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name, &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!m) throw InputError(source_path + ": MuJoCo could not compile the generated MJCF: " + error);
  return m;
}


}  // namespace phd::physics
