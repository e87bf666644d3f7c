#include "physics/mujoco_world.h"

#include <mujoco/mujoco.h>

#include <cmath>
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

void write_body(const RobotModel& m, const MujocoWorldOptions& o, int link, const Eigen::Isometry3d& parent_from_body,
                int depth, std::ostringstream& x) {
  const Link& l = m.links[link];
  const std::string ind(2 * depth, ' ');
  x << ind << "<body name=\"" << l.name << "\" pos=\"" << vec(parent_from_body.translation()) << "\" quat=\""
    << quat(parent_from_body.linear()) << "\">\n";
  if (link == 0) {
    x << ind << "  <freejoint name=\"root\"/>\n";
  } else {
    const Joint& j = m.joints[l.parent_joint];
    if (j.moves()) {
      const double a = o.armature_kgm2.empty() ? 0.0 : o.armature_kgm2[j.dof_index];
      x << ind << "  <joint name=\"" << j.name << "\" type=\"" << (j.type == JointType::Prismatic ? "slide" : "hinge")
        << "\" axis=\"" << vec(j.axis) << "\" armature=\"" << a << "\" damping=\"" << j.damping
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
  for (const CollisionShape& c : l.collisions) {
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

void MujocoWorldOptions::validate(const RobotModel& model) const {
  if (!(std::isfinite(dt_s) && dt_s > 0.0 && dt_s <= 0.1)) throw std::invalid_argument("dt_s: expected (0, 0.1] s");
  if (!gravity_mps2.allFinite()) throw std::invalid_argument("gravity_mps2: expected finite numbers");
  if (!(std::isfinite(ground_friction) && ground_friction >= 0.0)) {
    throw std::invalid_argument("ground_friction: expected a number >= 0");
  }
  if (!armature_kgm2.empty() && static_cast<int>(armature_kgm2.size()) != model.num_dofs) {
    throw std::invalid_argument("armature_kgm2: expected " + std::to_string(model.num_dofs) + " values");
  }
}

std::string mjcf_from_model(const RobotModel& model, const MujocoWorldOptions& o) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"" << model.name << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << o.dt_s << "\" gravity=\"" << vec(o.gravity_mps2) << "\" integrator=\"Euler\"/>\n"
    << "  <default><geom friction=\"" << o.ground_friction << " 0.005 0.0001\"/></default>\n"
    << "  <worldbody>\n"
    << "    <geom name=\"ground\" type=\"plane\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\"/>\n";
  std::ostringstream body;
  write_body(model, o, 0, Eigen::Isometry3d::Identity(), 2, body);
  x << body.str() << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

struct MujocoWorld::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> qpos_adr, dof_adr;  // [num_dofs]
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

MujocoWorld::MujocoWorld(std::shared_ptr<const RobotModel> model, const MujocoWorldOptions& options)
    : model_(std::move(model)), impl_(std::make_unique<Impl>()) {
  if (!model_) throw std::invalid_argument("MujocoWorld: null model");
  options.validate(*model_);
  const std::string xml = mjcf_from_model(*model_, options);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "phd_model.xml";
  if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MujocoWorld: cannot create the in-memory MJCF file");
  }
  const int idx = mj_findFileVFS(&vfs, name);
  std::memcpy(vfs.filedata[idx], xml.data(), xml.size());
  char error[1000] = "";
  impl_->m = mj_loadXML(name, &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!impl_->m) throw InputError(model_->source_path + ": MuJoCo could not compile the generated MJCF: " + error);
  impl_->d = mj_makeData(impl_->m);
  for (int dof = 0; dof < model_->num_dofs; ++dof) {
    const std::string& jn = model_->joints[model_->dof_joints[dof]].name;
    const int id = mj_name2id(impl_->m, mjOBJ_JOINT, jn.c_str());
    if (id < 0) throw InputError(model_->source_path + ": MuJoCo model has no joint '" + jn + "'");
    impl_->qpos_adr.push_back(impl_->m->jnt_qposadr[id]);
    impl_->dof_adr.push_back(impl_->m->jnt_dofadr[id]);
  }
}

MujocoWorld::~MujocoWorld() = default;

void MujocoWorld::set_state(const Eigen::Isometry3d& t, const Eigen::VectorXd& q) {
  if (q.size() != model_->num_dofs) throw std::invalid_argument("MujocoWorld::set_state: q has the wrong size");
  Impl& s = *impl_;
  mj_resetData(s.m, s.d);
  const Eigen::Quaterniond r(t.linear());
  const double root[7] = {t.translation().x(), t.translation().y(), t.translation().z(), r.w(), r.x(), r.y(), r.z()};
  for (int i = 0; i < 7; ++i) s.d->qpos[i] = root[i];
  for (int dof = 0; dof < q.size(); ++dof) s.d->qpos[s.qpos_adr[dof]] = q[dof];
  mj_forward(s.m, s.d);
}

void MujocoWorld::set_joint_torques(const Eigen::VectorXd& tau) {
  if (tau.size() != model_->num_dofs) throw std::invalid_argument("MujocoWorld::set_joint_torques: wrong size");
  for (int dof = 0; dof < tau.size(); ++dof) impl_->d->qfrc_applied[impl_->dof_adr[dof]] = tau[dof];
}

void MujocoWorld::step() { mj_step(impl_->m, impl_->d); }
double MujocoWorld::time_s() const { return impl_->d->time; }

void MujocoWorld::joint_positions(Eigen::VectorXd& q) const {
  q.resize(model_->num_dofs);
  for (int dof = 0; dof < q.size(); ++dof) q[dof] = impl_->d->qpos[impl_->qpos_adr[dof]];
}

void MujocoWorld::joint_velocities(Eigen::VectorXd& qd) const {
  qd.resize(model_->num_dofs);
  for (int dof = 0; dof < qd.size(); ++dof) qd[dof] = impl_->d->qvel[impl_->dof_adr[dof]];
}

Eigen::Isometry3d MujocoWorld::root_pose() const {
  const double* p = impl_->d->qpos;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  t.linear() = Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized().toRotationMatrix();
  return t;
}

int MujocoWorld::num_contacts() const { return impl_->d->ncon; }

}  // namespace phd::physics
