// SPDX-License-Identifier: BSD-3-Clause
// Bullet multibody world (Featherstone, double precision) hosting robots built from a RobotModel.
//
//   World world({.dt_s = 1e-3});                       // the mutable simulation
//   int rod = world.add_body(model, {.fixed_base = true});
//   loop: world.set_joint_torques(rod, tau); world.step(); world.joint_positions(rod, q);
//
// Every body is created with Bullet's defaults that would bias a damping study switched off:
// no linear/angular damping (default 0.04), no joint-speed clamp, no sleeping, gyroscopic term on.
// Joint damping from the URDF <dynamics> is applied as an explicit torque -c*qd, joint friction as a
// velocity motor of bounded impulse, joint limits as Bullet limit constraints (both optional).
// The Bullet link frame is the principal inertial frame; all poses given here are URDF link frames.
// A <mimic> joint follows its master (q_m = multiplier q + offset) through a gear constraint; its steps
// go through the dynamics world (the constraint makes a row every step).
//
// A step that can involve no contact and no constraint row (no body with collision shapes, no friction
// motor, every joint strictly inside its limits) skips btMultiBodyDynamicsWorld's collision detection,
// islands and solver set-up and runs on each btMultiBody the stages the world runs on it (gravity,
// articulated-body accelerations, velocity update, position integration, force clearing) in the
// world's order: the same numbers bit for bit. Other steps go through the world.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "physics/robot_model.h"

class btMultiBody;
class btMultiBodyDynamicsWorld;

namespace phd::physics {

struct WorldOptions {
  double dt_s = 1e-3;                                    // fixed step
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
  int solver_iterations = 10;                            // contact/limit constraint solver iterations
  bool ground_plane = false;                             // static plane z = 0
  double ground_friction = 0.8;                          // Coulomb coefficient of the plane
  bool direct_steps = true;  // contact-free steps bypass the dynamics world (same numbers; false: never)
  void validate() const;                                 // throws std::invalid_argument naming the field
};

struct BodyOptions {
  bool fixed_base = true;
  Eigen::Isometry3d world_from_root = Eigen::Isometry3d::Identity();
  bool collisions = true;             // create colliders from the URDF <collision> shapes
  bool self_collision = false;
  bool joint_limits = true;           // Bullet limit constraints from URDF <limit>
  double link_friction = 0.8;         // Coulomb coefficient of every link collider
  // [num_dofs] reflected rotor inertia per DoF [kg m^2] (empty: none). Bullet has no armature, so it is
  // added to the child link as rotational inertia about the joint axis: exact for M_jj, and it couples
  // to the parent's rotation about that axis as a rotor with gear ratio 1 would.
  std::vector<double> armature_kgm2;
};

struct ContactInfo {
  int link = -1;                                          // model link index of the body in contact
  Eigen::Vector3d position_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ(); // unit, pointing into the body
  Eigen::Vector3d force_world_N = Eigen::Vector3d::Zero(); // on the body: normal plus friction
  double normal_force_N = 0.0;
};

class World {
 public:
  explicit World(const WorldOptions& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Builds a btMultiBody from the model. The model must outlive nothing: the World keeps a reference.
  int add_body(std::shared_ptr<const RobotModel> model, const BodyOptions& options);

  const RobotModel& model(int body) const;
  double time_s() const;
  double dt_s() const;
  int num_dofs(int body) const;

  // Joint state, [num_dofs] in model DoF order. The out-parameter forms do not allocate once sized.
  void joint_positions(int body, Eigen::VectorXd& q_rad) const;
  void joint_velocities(int body, Eigen::VectorXd& qd_rad_s) const;
  Eigen::VectorXd joint_positions(int body) const;
  Eigen::VectorXd joint_velocities(int body) const;
  void set_joint_state(int body, const Eigen::VectorXd& q_rad, const Eigen::VectorXd& qd_rad_s);

  // Root link (URDF frame) pose and velocity of its origin, world frame. Settable for floating bases.
  Eigen::Isometry3d root_pose(int body) const;
  Eigen::Vector3d root_linear_velocity(int body) const;   // m/s
  Eigen::Vector3d root_angular_velocity(int body) const;  // rad/s
  void set_root_state(int body, const Eigen::Isometry3d& world_from_root, const Eigen::Vector3d& v_mps,
                      const Eigen::Vector3d& w_rad_s);

  // Inputs for the next step only (cleared by step()).
  void set_joint_torques(int body, const Eigen::VectorXd& tau_Nm);
  void add_external_force(int body, int link, const Eigen::Vector3d& force_world_N,
                          const Eigen::Vector3d& point_world_m);

  void step();
  // Steps taken so far that bypassed the dynamics world (see the top of this file).
  std::int64_t direct_steps() const;

  // Changes a link's mass between two steps, the state kept: its inertia tensor scales with the mass
  // about the same centre of mass (as UrdfLoadOptions::link_mass_kg does when a model is loaded), so a
  // World whose link mass is set equals one built from the model loaded with that mass. model(body)
  // then reports the new mass. Throws std::invalid_argument for a bad link or mass, and when the link
  // shares its Bullet body with links fixed to it whose combined centre of mass would move.
  void set_link_mass(int body, int link, double mass_kg);

  Eigen::Isometry3d link_pose(int body, int link) const;   // world_from_link, URDF frame
  void link_poses(int body, std::vector<Eigen::Isometry3d>& out) const;
  Eigen::Vector3d center_of_mass(int body) const;          // world, m
  std::vector<ContactInfo> contacts(int body) const;        // after the last step

  // Throws SimulationError("... at t = T s, joint 'J': ...") when a state is not finite or runs away
  // (|qd| above max_speed_rad_s).
  void check_state(int body, double max_speed_rad_s = 1e3) const;

  btMultiBody* native_body(int body);
  btMultiBodyDynamicsWorld* native_world();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phd::physics
