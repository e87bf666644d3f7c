// Rigid-body model of a floating-base robot for whole-body control, computed with DART from the same URDF
// the Bullet World simulates. Fills ctrl::FloatingBaseState (controllers/floating_base_state.h):
//
//   qdot = [ w_base (3) ; v_base (3) ; qd_joints (n) ]     base twist in the BASE frame, angular first
//   M(q) qddot + h(q, qdot) = S' tau + sum_i J_i(q)' f_i,   S = [0_{n x 6}  I_n]
//   x_ddot_i = J_i qddot + Jdot_i qdot                      (world-frame point / frame accelerations)
//
// The base velocity convention is DART's FreeJoint convention; joints follow the RobotModel DoF order
// (DART's own DoF order is mapped to it in one place, dart_model.cc: DofMap). DART is a private
// dependency: this header does not include it.
//
//   DartRobotModel model(robot_model, options);
//   loop: model.set_state_from_world(world, body);   // or set_state(world_from_base, q, qdot)
//         model.update(state);                          // M, h, COM, frames, contact points
//
// Armature (reflected rotor inertia a_j per DoF) is modelled like physics::World does in Bullet unless
// ArmatureModel::Diagonal is chosen:
//   ChildLinkInertia: a_j * axis axis' is added to the child link's rotational inertia. Kinetic energy
//     0.5 a_j (axis . w_child)^2 = 0.5 a_j (axis . w_parent + qd_j)^2: M_jj gains a_j exactly, and the
//     rotor also couples to the parent's rotation about the axis as a rotor of gear ratio 1 would.
//   Diagonal: only M_jj += a_j (the limit of a rotor of infinite gear ratio; what MuJoCo's armature is).
// The two agree on M_jj; they differ by a_j (axis . w_parent)-terms, see tests/physics/draco_model_test.cc.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "controllers/floating_base_state.h"
#include "physics/robot_model.h"

namespace phd::physics {

class World;

// A task frame rigidly attached to a link.
struct TaskFrameSpec {
  std::string name;                                        // e.g. "left_foot"
  std::string link;                                        // RobotModel link name
  Eigen::Isometry3d link_from_frame = Eigen::Isometry3d::Identity();
};

// A candidate contact point rigidly attached to a link.
struct ContactPointSpec {
  std::string name;                                        // e.g. "left_toe"
  std::string link;
  Eigen::Vector3d position_link_m = Eigen::Vector3d::Zero();
};

enum class ArmatureModel { ChildLinkInertia, Diagonal };

struct DartModelOptions {
  std::vector<double> armature_kgm2;                       // [num_dofs] kg m^2, empty: none
  ArmatureModel armature_model = ArmatureModel::ChildLinkInertia;  // ChildLinkInertia matches World
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
  std::vector<TaskFrameSpec> frames;
  std::vector<ContactPointSpec> contacts;
  // Throws std::invalid_argument naming the field (sizes, negative armature, unknown link names).
  void validate(const RobotModel& model) const;
};

class DartRobotModel {
 public:
  // Loads model.source_path with dart::utils::DartLoader as a floating-base skeleton (root FreeJoint).
  // Throws InputError when DART cannot read the file or its joints do not match the RobotModel.
  DartRobotModel(std::shared_ptr<const RobotModel> model, const DartModelOptions& options);
  ~DartRobotModel();
  DartRobotModel(const DartRobotModel&) = delete;
  DartRobotModel& operator=(const DartRobotModel&) = delete;

  const RobotModel& model() const { return *model_; }
  const DartModelOptions& options() const { return options_; }
  int nv() const { return 6 + model_->num_dofs; }
  int num_dofs() const { return model_->num_dofs; }

  // qdot in the contract convention (see top). q_joints, qd: [num_dofs] in RobotModel DoF order.
  void set_state(const Eigen::Isometry3d& world_from_base, const Eigen::VectorXd& q_joints,
                 const Eigen::VectorXd& qdot);
  // Reads root pose and velocity and joint state of a floating body of a physics::World.
  void set_state_from_world(const World& world, int body);
  double time_s() const { return time_s_; }
  void set_time(double t_s) { time_s_ = t_s; }

  // Fills every field of out for the current state. Sizes out on the first call; afterwards it does not
  // allocate (frames and contacts keep their names and order from the options).
  void update(ctrl::FloatingBaseState& out) const;

  // Contract base twist from a World's root velocities: [R' w_world ; R' v_origin_world].
  static Eigen::Matrix<double, 6, 1> base_twist_from_world(const Eigen::Isometry3d& world_from_base,
                                                           const Eigen::Vector3d& w_world_rad_s,
                                                           const Eigen::Vector3d& v_origin_world_mps);

  // Forward dynamics with DART's articulated-body algorithm: qddot [nv] for joint torques tau
  // [num_dofs] (no contacts), in the contract convention. For cross-checks.
  Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& tau_Nm) const;

 private:
  struct Impl;
  std::shared_ptr<const RobotModel> model_;
  DartModelOptions options_;
  double time_s_ = 0.0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phd::physics
