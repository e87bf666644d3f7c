// SPDX-License-Identifier: BSD-3-Clause
// Cross-checks of the DART whole-body-control model of the DRACO-like biped against the Bullet World and
// the RobotModel's own forward kinematics. Random states are seeded. Tolerances reached (and asserted):
//   M^-1 S' e_i and -M^-1 h vs Bullet's one-step acceleration response: 1e-7 relative (armature modelled
//   the same way in both); Jacobians vs central differences (eps 1e-6) of Bullet link poses and of
//   forward_kinematics: 1e-7; Jdot*qdot vs second differences (eps 1e-4) of Bullet poses: 1e-5;
//   total mass 1e-12, COM 1e-12 m.
#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "physics/dart_model.h"
#include "physics/mujoco_model.h"
#include "physics/draco_robot.h"
#include "physics/kinematics.h"
#include "physics/world.h"

namespace phd::physics {
namespace {

const std::string kUrdf = std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + draco::kUrdfPath;

Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// T * exp(t [w; v]) for a body-frame twist (exact SE(3) exponential).
Eigen::Isometry3d integrate_base(const Eigen::Isometry3d& T, const Eigen::Matrix<double, 6, 1>& twist, double t) {
  const Eigen::Vector3d w = twist.head<3>() * t, v = twist.tail<3>() * t;
  const double th = w.norm();
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (th > 1e-12) {
    const Eigen::Matrix3d K = hat(w);
    R = Eigen::AngleAxisd(th, w / th).toRotationMatrix();
    V += (1.0 - std::cos(th)) / (th * th) * K + (th - std::sin(th)) / (th * th * th) * K * K;
  }
  Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
  d.linear() = R;
  d.translation() = V * v;
  return T * d;
}

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

struct State {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::VectorXd q, qdot;
};

// s moved by h along generalised velocity i: the base along a unit body twist (i < 6), else joint i - 6.
State perturbed(const State& s, int i, double h) {
  State out = s;
  if (i < 6) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e[i] = 1.0;
    out.T = integrate_base(s.T, e, h);
  } else {
    out.q[i - 6] += h;
  }
  return out;
}

State random_state(std::mt19937& rng, int n_dofs, double speed) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  Eigen::Quaterniond quat(u(rng), u(rng), u(rng), u(rng));
  s.T.linear() = quat.normalized().toRotationMatrix();
  s.T.translation() = Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng));
  s.q = Eigen::VectorXd(n_dofs);
  for (int i = 0; i < n_dofs; ++i) s.q[i] = 0.7 * u(rng);
  s.qdot = Eigen::VectorXd(6 + n_dofs);
  for (int i = 0; i < s.qdot.size(); ++i) s.qdot[i] = speed * u(rng);
  return s;
}

class DracoModel : public ::testing::Test {
 protected:
  void SetUp() override { model = draco::load(kUrdf, /*load_meshes=*/false); }

  // A Bullet world without ground, limits or colliders, to read the free-flight dynamics.
  int add_free_body(World& world, bool armature) {
    BodyOptions o;
    o.fixed_base = false;
    o.collisions = false;
    o.joint_limits = false;
    if (armature) o.armature_kgm2 = draco::armature_kgm2(*model);
    return world.add_body(model, o);
  }
  void set_world_state(World& world, int body, const State& s) {
    const Eigen::Matrix3d R = s.T.linear();
    world.set_root_state(body, s.T, R * s.qdot.segment<3>(3), R * s.qdot.head<3>());
    world.set_joint_state(body, s.q, s.qdot.tail(model->num_dofs));
  }
  // Bullet's observable acceleration after one step from s: [w_dot world; base COM accel world; qdd].
  Eigen::VectorXd bullet_acceleration(World& world, int body, const State& s, const Eigen::VectorXd& tau) {
    set_world_state(world, body, s);
    btMultiBody* mb = world.native_body(body);
    const Eigen::Vector3d w0 = eig(mb->getBaseOmega()), v0 = eig(mb->getBaseVel());
    const Eigen::VectorXd qd0 = world.joint_velocities(body);
    world.set_joint_torques(body, tau);
    world.step();
    Eigen::VectorXd a(6 + model->num_dofs);
    a.head<3>() = (eig(mb->getBaseOmega()) - w0) / world.dt_s();
    a.segment<3>(3) = (eig(mb->getBaseVel()) - v0) / world.dt_s();
    a.tail(model->num_dofs) = (world.joint_velocities(body) - qd0) / world.dt_s();
    return a;
  }
  // The same observables predicted from a contract qddot at state s.
  Eigen::VectorXd observable(const State& s, const Eigen::VectorXd& qdd) {
    const Eigen::Matrix3d R = s.T.linear();
    const Eigen::Vector3d c = model->links[0].inertial.link_from_com.translation();
    const Eigen::Vector3d w = s.qdot.head<3>(), v = s.qdot.segment<3>(3);
    const Eigen::Vector3d wd = qdd.head<3>(), vd = qdd.segment<3>(3);
    Eigen::VectorXd a(qdd.size());
    a.head<3>() = R * wd;
    a.segment<3>(3) = R * (vd + wd.cross(c) + w.cross(v) + w.cross(w.cross(c)));
    a.tail(model->num_dofs) = qdd.tail(model->num_dofs);
    return a;
  }

  std::shared_ptr<const RobotModel> model;
};

// The Bullet cross-checks run for both libraries' models.
class DracoControlModel : public DracoModel, public ::testing::WithParamInterface<ControlModelLibrary> {
 protected:
  std::unique_ptr<ControlModel> make(const ControlModelOptions& o) { return make_control_model(GetParam(), model, o); }
};
INSTANTIATE_TEST_SUITE_P(Libraries, DracoControlModel,
                         ::testing::Values(ControlModelLibrary::Dart, ControlModelLibrary::Mujoco),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST_F(DracoModel, UrdfHasTheDracoLayout) {
  EXPECT_EQ(model->links.size(), 11u);
  EXPECT_EQ(model->num_dofs, 10);
  EXPECT_NEAR(model->total_mass_kg(), 36.21, 1e-9);
  const auto names = draco::leg_joint_names("l");
  const Eigen::Vector3d axes[5] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY()};
  for (int k = 0; k < 5; ++k) {
    const Joint& j = model->joints[model->joint_index(names[k])];
    EXPECT_TRUE(j.axis.isApprox(axes[k])) << names[k];
    EXPECT_TRUE(j.has_position_limits) << names[k];
    EXPECT_GT(j.effort_limit, 0.0) << names[k];
  }
  const Link& foot = model->links[model->link_index("l_foot")];
  ASSERT_EQ(foot.collisions.size(), 2u);
  for (const auto& c : foot.collisions) {
    EXPECT_EQ(c.geometry.kind, Geometry::Kind::Sphere);
    EXPECT_NEAR(c.link_from_shape.translation().z() - c.geometry.radius_m, -draco::kSoleDepth_m, 1e-12);
    EXPECT_EQ(c.link_from_shape.translation().y(), 0.0);  // a line foot: no roll moment
  }
  // Foot inertia about the ankle axis (y through the frame origin), about 0.0016 kg m^2.
  const Eigen::Vector3d r = foot.inertial.link_from_com.translation();
  EXPECT_NEAR(foot.inertial.inertia_kgm2(1, 1) + foot.inertial.mass_kg * (r.x() * r.x() + r.z() * r.z()), 0.0016,
              1e-4);
}

TEST_F(DracoModel, NominalStanceHasFlatFeetOnTheGround) {
  const Eigen::VectorXd q = draco::nominal_joint_positions(*model);
  const Eigen::Isometry3d root = draco::standing_root_pose(*model, q);
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(*model, root, q, poses);
  for (const auto& c : draco::contact_points()) {
    const Eigen::Isometry3d& foot = poses[model->link_index(c.link)];
    EXPECT_TRUE(foot.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12)) << c.name;
    EXPECT_NEAR((foot * c.position_link_m).z(), 0.0, 1e-12) << c.name;
  }
  DartRobotModel dart(model, draco::control_model_options(*model));
  dart.set_state(root, q, Eigen::VectorXd::Zero(dart.nv()));
  ctrl::FloatingBaseState st;
  dart.update(st);
  const int hip = model->joints[model->joint_index("l_hip_pitch")].dof_index;
  std::printf("nominal stance: hip pitch %.4f rad, knee %.2f rad, torso origin z = %.4f m, COM = (%.5f, %.5f, %.4f) m\n",
              q[hip], q[hip + 1], root.translation().z(), st.com_world_m.x(), st.com_world_m.y(), st.com_world_m.z());
  // COM over the midpoint of the sole centres (the feet midpoint is the world origin), at a height of
  // about 0.64 m (the public figures say 0.65-0.7 m for their geometry).
  EXPECT_LT(std::abs(st.com_world_m.x()), 1e-9);
  EXPECT_LT(std::abs(st.com_world_m.y()), 1e-3);
  EXPECT_GT(st.com_world_m.z(), 0.62);
  EXPECT_LT(st.com_world_m.z(), 0.70);
  EXPECT_LT((st.com_world_m - draco::com_over_feet(*model, q)).norm(), 1e-12);
}

TEST_F(DracoModel, StandsOnBothLineFeetInBulletUnderJointPd) {
  World world({.dt_s = 1e-3, .ground_plane = true, .ground_friction = 0.7});
  const Eigen::VectorXd q0 = draco::nominal_joint_positions(*model);
  const int body = world.add_body(model, draco::body_options(*model, draco::standing_root_pose(*model, q0)));
  world.set_joint_state(body, q0, Eigen::VectorXd::Zero(model->num_dofs));
  Eigen::VectorXd q, qd, tau(model->num_dofs);
  const auto arm = draco::armature_kgm2(*model);
  for (int k = 0; k < 1500; ++k) {
    world.joint_positions(body, q);
    world.joint_velocities(body, qd);
    for (int d = 0; d < model->num_dofs; ++d) {
      const bool ankle = arm[d] < draco::kHipArmature_kgm2;
      // Stiff ankles: the gravitational stiffness m g h_com ~ 230 N m/rad must be beaten by the two
      // ankles (a balance controller is the WBC's job). kd dt / I = 0.76 < 2 with the ankle armature.
      tau[d] = (ankle ? 300.0 : 1000.0) * (q0[d] - q[d]) - (ankle ? 5.0 : 50.0) * qd[d];
    }
    world.set_joint_torques(body, tau);
    world.step();
    world.check_state(body);
  }
  const auto contacts = world.contacts(body);
  double fz = 0.0;
  int feet_points = 0;
  for (const auto& c : contacts) {
    fz += c.force_world_N.z();
    const std::string& link = model->links[c.link].name;
    feet_points += link == "l_foot" || link == "r_foot";
  }
  EXPECT_EQ(feet_points, static_cast<int>(contacts.size()));
  EXPECT_EQ(feet_points, 4);
  EXPECT_NEAR(fz, model->total_mass_kg() * 9.81, 0.02 * model->total_mass_kg() * 9.81);
  EXPECT_LT(world.center_of_mass(body).head<2>().norm(), 0.03);   // still over the feet
  EXPECT_GT(world.center_of_mass(body).z(), 0.6);                   // sagged by less than 5 cm
}

TEST_P(DracoControlModel, TotalMassAndComAgreeWithBullet) {
  World world({.gravity_mps2 = Eigen::Vector3d::Zero()});
  const int body = add_free_body(world, true);
  const auto cmp = make(draco::control_model_options(*model));
  ControlModel& cmodel = *cmp;
  std::mt19937 rng(7);
  ctrl::FloatingBaseState st;
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(rng, model->num_dofs, 1.0);
    set_world_state(world, body, s);
    cmodel.set_state_from_world(world, body);
    cmodel.update(st);
    EXPECT_LT((st.com_world_m - world.center_of_mass(body)).norm(), 1e-12);
    EXPECT_LT((st.qdot - s.qdot).norm(), 1e-12);  // the velocity convention round trip through World
    EXPECT_NEAR(st.M(3, 3), model->total_mass_kg(), 1e-12);
  }
}

// M^-1 S' e_i from DART's mass matrix against Bullet's acceleration response to a unit joint torque
// (zero velocity and gravity, so the response is M^-1 S' e_i alone).
TEST_P(DracoControlModel, MassMatrixInverseMatchesBulletUnitTorqueResponse) {
  for (bool armature : {false, true}) {
    World world({.dt_s = 1e-6, .gravity_mps2 = Eigen::Vector3d::Zero()});
    const int body = add_free_body(world, armature);
    ControlModelOptions o = draco::control_model_options(*model);
    o.gravity_mps2.setZero();
    if (!armature) o.armature_kgm2.clear();
    const auto cmp = make(o);
    ControlModel& cmodel = *cmp;
    std::mt19937 rng(11);
    double worst = 0.0;
    for (int trial = 0; trial < 4; ++trial) {
      State s = random_state(rng, model->num_dofs, 0.0);
      cmodel.set_state(s.T, s.q, s.qdot);
      ctrl::FloatingBaseState st;
      cmodel.update(st);
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(st.M);
      for (int i = 0; i < model->num_dofs; ++i) {
        Eigen::VectorXd tau = Eigen::VectorXd::Zero(model->num_dofs), rhs = Eigen::VectorXd::Zero(cmodel.nv());
        tau[i] = 1.0;
        rhs[6 + i] = 1.0;
        const Eigen::VectorXd predicted = observable(s, ldlt.solve(rhs));
        const Eigen::VectorXd measured = bullet_acceleration(world, body, s, tau);
        const double err = (predicted - measured).norm() / predicted.norm();
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-7) << "armature " << armature << " trial " << trial << " torque on DoF " << i;
      }
    }
    std::printf("M^-1 S' e_i vs Bullet (armature %s): worst relative error %.2e\n", armature ? "on" : "off", worst);
  }
}

// Our mass matrix (summed from link Jacobians and inertias) against DART's own articulated-body forward
// dynamics, an independent algorithm: M (qdd(S' e_i) - qdd(0)) = S' e_i, and M is symmetric.
TEST_F(DracoModel, MassMatrixMatchesDartArticulatedBodyForwardDynamics) {
  DartRobotModel dart(model, draco::control_model_options(*model));
  std::mt19937 rng(17);
  double worst = 0.0;
  for (int trial = 0; trial < 4; ++trial) {
    const State s = random_state(rng, model->num_dofs, 1.5);
    dart.set_state(s.T, s.q, s.qdot);
    ctrl::FloatingBaseState st;
    dart.update(st);
    EXPECT_LT((st.M - st.M.transpose()).norm(), 1e-12 * st.M.norm()) << "trial " << trial;
    const Eigen::VectorXd qdd0 = dart.forward_dynamics(Eigen::VectorXd::Zero(model->num_dofs));
    for (int i = 0; i < model->num_dofs; ++i) {
      Eigen::VectorXd tau = Eigen::VectorXd::Zero(model->num_dofs), expected = Eigen::VectorXd::Zero(dart.nv());
      tau[i] = 1.0;
      expected[6 + i] = 1.0;
      const Eigen::VectorXd got = st.M * (dart.forward_dynamics(tau) - qdd0);
      const double err = (got - expected).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-9) << "trial " << trial << " torque on DoF " << i;
    }
  }
  std::printf("M (ABA response to S' e_i) vs S' e_i: worst error %.2e\n", worst);
}

// h (Coriolis, centrifugal, gravity): -M^-1 h against Bullet's zero-torque acceleration at random states.
TEST_P(DracoControlModel, GravityAndCoriolisMatchBulletZeroTorqueAcceleration) {
  World world({.dt_s = 1e-6});
  const int body = add_free_body(world, true);
  const auto cmp = make(draco::control_model_options(*model));
  ControlModel& cmodel = *cmp;
  std::mt19937 rng(13);
  double worst = 0.0, worst_aba = 0.0;
  for (int trial = 0; trial < 8; ++trial) {
    const State s = random_state(rng, model->num_dofs, 2.0);
    cmodel.set_state(s.T, s.q, s.qdot);
    ctrl::FloatingBaseState st;
    cmodel.update(st);
    const Eigen::VectorXd qdd = st.M.ldlt().solve(-st.h);
    const Eigen::VectorXd measured = bullet_acceleration(world, body, s, Eigen::VectorXd::Zero(model->num_dofs));
    const Eigen::VectorXd predicted = observable(s, qdd);
    const double err = (predicted - measured).norm() / measured.norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-7) << "trial " << trial;
    // forward_dynamics() agrees with M and h: for DART an independent algorithm (articulated body).
    const double err_aba = (cmodel.forward_dynamics(Eigen::VectorXd::Zero(model->num_dofs)) - qdd).norm() / qdd.norm();
    worst_aba = std::max(worst_aba, err_aba);
    EXPECT_LT(err_aba, 1e-9);
  }
  std::printf("-M^-1 h vs Bullet zero-torque acceleration: worst relative error %.2e (ABA vs M,h %.2e)\n", worst,
              worst_aba);
}

// ChildLinkInertia armature adds sum_j a_j g_j g_j' to M, g_j' = axis_j' J_w(child_j) (so M_jj also gains
// the armatures of parallel downstream joints); Diagonal adds diag(a). Both checked exactly; the figure
// printed is how far the diagonal model's accelerations are from Bullet's.
TEST_P(DracoControlModel, ArmatureModelsDifferByTheParentCouplingOnly) {
  ControlModelOptions o = draco::control_model_options(*model);
  ControlModelOptions none = o, diag = o;
  none.armature_kgm2.clear();
  diag.armature_model = ArmatureModel::Diagonal;
  const auto pc = make(o), pn = make(none), pd = make(diag);
  ControlModel &m_child = *pc, &m_none = *pn, &m_diag = *pd;
  World world({.dt_s = 1e-6});
  const int body = add_free_body(world, true);
  std::mt19937 rng(17);
  double worst_unit = 0.0, worst_free = 0.0;
  for (int trial = 0; trial < 4; ++trial) {
    const State s = random_state(rng, model->num_dofs, 2.0);
    ctrl::FloatingBaseState a, b, c;
    m_child.set_state(s.T, s.q, s.qdot);
    m_none.set_state(s.T, s.q, s.qdot);
    m_diag.set_state(s.T, s.q, s.qdot);
    m_child.update(a);
    m_none.update(b);
    m_diag.update(c);
    Eigen::MatrixXd expected = b.M;
    std::vector<Eigen::Isometry3d> poses;
    forward_kinematics(*model, s.T, s.q, poses);
    for (int d = 0; d < model->num_dofs; ++d) {
      const Joint& j = model->joints[model->dof_joints[d]];
      // g: the child link's angular velocity along the joint axis per unit of each generalised velocity,
      // from central differences of forward_kinematics (independent of DART).
      Eigen::RowVectorXd g(m_child.nv());
      const double eps = 1e-6;
      for (int i = 0; i < m_child.nv(); ++i) {
        const State p = perturbed(s, i, eps), m = perturbed(s, i, -eps);
        std::vector<Eigen::Isometry3d> pp, pm;
        forward_kinematics(*model, p.T, p.q, pp);
        forward_kinematics(*model, m.T, m.q, pm);
        const Eigen::Vector3d w = rotation_vector(pp[j.child_link].linear() * pm[j.child_link].linear().transpose()) / (2 * eps);
        g[i] = (poses[j.child_link].linear() * j.axis).dot(w);
      }
      expected += o.armature_kgm2[d] * g.transpose() * g;
    }
    EXPECT_LT((a.M - expected).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    Eigen::VectorXd diag_a = Eigen::VectorXd::Zero(m_diag.nv());
    for (int d = 0; d < model->num_dofs; ++d) diag_a[6 + d] = o.armature_kgm2[d];
    EXPECT_LT((c.M - b.M - Eigen::MatrixXd(diag_a.asDiagonal())).cwiseAbs().maxCoeff(), 1e-12);
    // Difference of the diagonal model against Bullet: unit torque responses and the free response.
    for (int i = 0; i < model->num_dofs; ++i) {
      Eigen::VectorXd tau = Eigen::VectorXd::Zero(model->num_dofs), rhs = Eigen::VectorXd::Zero(m_diag.nv());
      tau[i] = 1.0;
      rhs[6 + i] = 1.0;
      State s0 = s;
      s0.qdot.setZero();
      Eigen::VectorXd qd_diag = c.M.ldlt().solve(rhs);
      const Eigen::VectorXd ref = bullet_acceleration(world, body, s0, tau) -
                                  bullet_acceleration(world, body, s0, Eigen::VectorXd::Zero(model->num_dofs));
      worst_unit = std::max(worst_unit, (observable(s0, qd_diag) - ref).norm() / ref.norm());
    }
    const Eigen::VectorXd free_ref = bullet_acceleration(world, body, s, Eigen::VectorXd::Zero(model->num_dofs));
    worst_free = std::max(worst_free, (observable(s, c.M.ldlt().solve(-c.h)) - free_ref).norm() / free_ref.norm());
  }
  std::printf("Diagonal armature model vs Bullet (gear-ratio-1 rotor): unit-torque response differs by up to %.1f%%, "
              "free response by up to %.2f%%\n", 100 * worst_unit, 100 * worst_free);
  // Largest where a joint's rotor rides on a light parent: the two hip-yaw rotors (0.02 kg m^2 each) are
  // rigid torso yaw inertia in Bullet, while the torso's own izz is 0.0178 kg m^2.
  EXPECT_GT(worst_unit, 1e-3);
}

TEST_P(DracoControlModel, JacobiansMatchFiniteDifferencesOfBulletPosesAndForwardKinematics) {
  World world({.gravity_mps2 = Eigen::Vector3d::Zero()});
  const int body = add_free_body(world, true);
  const auto cmp = make(draco::control_model_options(*model));
  ControlModel& cmodel = *cmp;
  std::mt19937 rng(19);
  const double eps = 1e-6;
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(rng, model->num_dofs, 1.0);
    cmodel.set_state(s.T, s.q, s.qdot);
    ctrl::FloatingBaseState st;
    cmodel.update(st);
    EXPECT_LT((st.com_velocity_mps - st.J_com * s.qdot).norm(), 1e-12);
    for (int i = 0; i < cmodel.nv(); ++i) {
      const State p = perturbed(s, i, eps), m = perturbed(s, i, -eps);
      std::vector<Eigen::Isometry3d> bp, bm, fp, fm;
      set_world_state(world, body, p);
      world.link_poses(body, bp);
      const Eigen::Vector3d com_p = world.center_of_mass(body);
      set_world_state(world, body, m);
      world.link_poses(body, bm);
      const Eigen::Vector3d com_m = world.center_of_mass(body);
      forward_kinematics(*model, p.T, p.q, fp);
      forward_kinematics(*model, m.T, m.q, fm);
      EXPECT_LT((st.J_com.col(i) - (com_p - com_m) / (2 * eps)).norm(), 1e-7) << "COM, column " << i;
      for (size_t f = 0; f < st.frames.size(); ++f) {
        const auto& spec = cmodel.options().frames[f];
        const int l = st.frames[f].link;
        for (const auto* poses : {&bp, &fp}) {
          const auto& plus = *poses;
          const auto& minus = poses == &bp ? bm : fm;
          const Eigen::Isometry3d tp = plus[l] * spec.link_from_frame, tm = minus[l] * spec.link_from_frame;
          Eigen::Matrix<double, 6, 1> fd;
          fd.head<3>() = rotation_vector(tp.linear() * tm.linear().transpose()) / (2 * eps);
          fd.tail<3>() = (tp.translation() - tm.translation()) / (2 * eps);
          EXPECT_LT((st.frames[f].J.col(i) - fd).norm(), 1e-7)
              << spec.name << (poses == &bp ? " (Bullet)" : " (FK)") << ", column " << i;
        }
      }
      for (size_t c = 0; c < st.contacts.size(); ++c) {
        const auto& spec = cmodel.options().contacts[c];
        const int l = st.contacts[c].link;
        const Eigen::Vector3d fd = (bp[l] * spec.position_link_m - bm[l] * spec.position_link_m) / (2 * eps);
        EXPECT_LT((st.contacts[c].J.col(i) - fd).norm(), 1e-7) << spec.name << ", column " << i;
        EXPECT_LT((st.contacts[c].position_world_m - world.link_pose(body, l) * spec.position_link_m).norm(), 1.0)
            << "sanity";
      }
    }
  }
}

// Jdot qdot = d^2 x / dt^2 along q(t) with constant generalised velocity (qddot = 0): second central
// differences of Bullet link poses (COM from World::center_of_mass) and, for angular rates, differences
// of the model's own angular Jacobians along the path.
TEST_P(DracoControlModel, JdotQdotMatchesSecondDifferencesAlongTheMotion) {
  World world({.gravity_mps2 = Eigen::Vector3d::Zero()});
  const int body = add_free_body(world, true);
  const auto cmp = make(draco::control_model_options(*model));
  ControlModel& cmodel = *cmp;
  std::mt19937 rng(23);
  const double eps = 1e-4;
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(rng, model->num_dofs, 1.5);
    auto along = [&](double t) {
      State x = s;
      x.T = integrate_base(s.T, s.qdot.head<6>(), t);
      x.q = s.q + t * s.qdot.tail(model->num_dofs);
      return x;
    };
    ctrl::FloatingBaseState st, sp, sm;
    cmodel.set_state(s.T, s.q, s.qdot);
    cmodel.update(st);
    State xp = along(eps), xm = along(-eps);
    cmodel.set_state(xp.T, xp.q, xp.qdot);
    cmodel.update(sp);
    cmodel.set_state(xm.T, xm.q, xm.qdot);
    cmodel.update(sm);
    std::vector<Eigen::Isometry3d> p0, pp, pm;
    set_world_state(world, body, s);
    world.link_poses(body, p0);
    const Eigen::Vector3d c0 = world.center_of_mass(body);
    set_world_state(world, body, xp);
    world.link_poses(body, pp);
    const Eigen::Vector3d cp = world.center_of_mass(body);
    set_world_state(world, body, xm);
    world.link_poses(body, pm);
    const Eigen::Vector3d cm = world.center_of_mass(body);
    EXPECT_LT((st.Jdot_qdot_com - (cp - 2 * c0 + cm) / (eps * eps)).norm(), 1e-5) << "COM";
    for (size_t f = 0; f < st.frames.size(); ++f) {
      const int l = st.frames[f].link;
      const auto& off = cmodel.options().frames[f].link_from_frame;
      const Eigen::Vector3d lin =
          ((pp[l] * off).translation() - 2 * (p0[l] * off).translation() + (pm[l] * off).translation()) / (eps * eps);
      const Eigen::Vector3d ang = (sp.frames[f].J.topRows<3>() - sm.frames[f].J.topRows<3>()) * s.qdot / (2 * eps);
      EXPECT_LT((st.frames[f].Jdot_qdot.tail<3>() - lin).norm(), 1e-5) << st.frames[f].name << " linear";
      EXPECT_LT((st.frames[f].Jdot_qdot.head<3>() - ang).norm(), 1e-5) << st.frames[f].name << " angular";
    }
    for (size_t c = 0; c < st.contacts.size(); ++c) {
      const int l = st.contacts[c].link;
      const Eigen::Vector3d& r = cmodel.options().contacts[c].position_link_m;
      const Eigen::Vector3d fd = (pp[l] * r - 2 * (p0[l] * r) + pm[l] * r) / (eps * eps);
      EXPECT_LT((st.contacts[c].Jdot_qdot - fd).norm(), 1e-5) << st.contacts[c].name;
    }
  }
}

// The two libraries' models of the same RobotModel agree field by field at random states, for each
// armature model (DART reads the URDF file, MuJoCo an MJCF generated from the RobotModel).
TEST_F(DracoModel, MujocoAndDartModelsAgree) {
  ControlModelOptions child = draco::control_model_options(*model);
  ControlModelOptions diag = child, none = child;
  diag.armature_model = ArmatureModel::Diagonal;
  none.armature_kgm2.clear();
  std::mt19937 rng(29);
  double worst_M = 0.0, worst_h = 0.0, worst_J = 0.0, worst_a = 0.0;
  for (const ControlModelOptions* o : {&child, &diag, &none}) {
    DartRobotModel dart(model, *o);
    MujocoRobotModel mj(model, *o);
    for (int trial = 0; trial < 6; ++trial) {
      const State s = random_state(rng, model->num_dofs, 2.0);
      ctrl::FloatingBaseState a, b;
      dart.set_state(s.T, s.q, s.qdot);
      mj.set_state(s.T, s.q, s.qdot);
      dart.update(a);
      mj.update(b);
      EXPECT_TRUE(b.world_from_base.isApprox(a.world_from_base, 1e-14));
      EXPECT_LT((b.q_joints - a.q_joints).norm(), 1e-15);
      EXPECT_LT((b.qdot - a.qdot).norm(), 1e-13);
      const double eM = (b.M - a.M).norm() / a.M.norm(), eh = (b.h - a.h).norm() / a.h.norm();
      worst_M = std::max(worst_M, eM);
      worst_h = std::max(worst_h, eh);
      EXPECT_LT(eM, 1e-12) << "trial " << trial;
      EXPECT_LT(eh, 1e-12) << "trial " << trial;
      EXPECT_LT((b.com_world_m - a.com_world_m).norm(), 1e-14);
      EXPECT_LT((b.com_velocity_mps - a.com_velocity_mps).norm(), 1e-13);
      worst_J = std::max(worst_J, (b.J_com - a.J_com).norm());
      worst_a = std::max(worst_a, (b.Jdot_qdot_com - a.Jdot_qdot_com).norm() / a.Jdot_qdot_com.norm());
      ASSERT_EQ(b.frames.size(), a.frames.size());
      for (size_t f = 0; f < a.frames.size(); ++f) {
        EXPECT_EQ(b.frames[f].name, a.frames[f].name);
        EXPECT_EQ(b.frames[f].link, a.frames[f].link);
        EXPECT_TRUE(b.frames[f].world_from_frame.isApprox(a.frames[f].world_from_frame, 1e-14)) << a.frames[f].name;
        worst_J = std::max(worst_J, (b.frames[f].J - a.frames[f].J).norm());
        worst_a = std::max(worst_a, (b.frames[f].Jdot_qdot - a.frames[f].Jdot_qdot).norm() / a.frames[f].Jdot_qdot.norm());
      }
      ASSERT_EQ(b.contacts.size(), a.contacts.size());
      for (size_t c = 0; c < a.contacts.size(); ++c) {
        EXPECT_EQ(b.contacts[c].name, a.contacts[c].name);
        EXPECT_EQ(b.contacts[c].link, a.contacts[c].link);
        EXPECT_LT((b.contacts[c].position_world_m - a.contacts[c].position_world_m).norm(), 1e-14);
        worst_J = std::max(worst_J, (b.contacts[c].J - a.contacts[c].J).norm());
        worst_a = std::max(worst_a, (b.contacts[c].Jdot_qdot - a.contacts[c].Jdot_qdot).norm() /
                                        a.contacts[c].Jdot_qdot.norm());
      }
      EXPECT_LT(worst_J, 1e-13) << "trial " << trial;
      EXPECT_LT(worst_a, 1e-12) << "trial " << trial;
    }
  }
  std::printf("MuJoCo vs DART model: M %.1e, h %.1e relative; Jacobians %.1e; Jdot qdot %.1e relative\n", worst_M,
              worst_h, worst_J, worst_a);
}

}  // namespace
}  // namespace phd::physics
