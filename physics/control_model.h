// SPDX-License-Identifier: BSD-3-Clause
// Rigid-body model of a floating-base robot for whole-body control: the interface the controllers'
// data contract (ctrl::FloatingBaseState, controllers/floating_base_state.h) is filled through, and the
// options both implementations share. Two libraries compute it from the same RobotModel:
//
//   DartRobotModel    (dart_model.h)    DART 6.12 loads the URDF file itself (the paper's simulator)
//   MujocoRobotModel  (mujoco_model.h)  MuJoCo 2.2 compiles an MJCF generated from the RobotModel
//
// They agree to round-off (DracoModel.MujocoAndDartModelsAgree) and both are cross-checked against the
// Bullet World (tests/physics/draco_model_test.cc). MuJoCo's update is about 3x cheaper than DART's
// (BM_DracoModelUpdate; figures in the README).
//
//   qdot = [ w_base (3) ; v_base (3) ; qd_joints (n) ]     base twist in the BASE frame, angular first
//   M(q) qddot + h(q, qdot) = S' tau + sum_i J_i(q)' f_i,   S = [0_{n x 6}  I_n]
//   x_ddot_i = J_i qddot + Jdot_i qdot                      (world-frame point / frame accelerations)
//
//   auto model = make_control_model(ControlModelLibrary::Mujoco, robot_model, options);
//   loop: model->set_state_from_world(world, body);   // or set_state(world_from_base, q, qdot)
//         model->update(state);                          // M, h, COM, frames, contact points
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

struct ControlModelOptions {
  std::vector<double> armature_kgm2;                       // [num_dofs] kg m^2, empty: none
  ArmatureModel armature_model = ArmatureModel::ChildLinkInertia;  // ChildLinkInertia matches World
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
  std::vector<TaskFrameSpec> frames;
  std::vector<ContactPointSpec> contacts;
  // Throws std::invalid_argument naming the field (sizes, negative armature, unknown link names,
  // duplicate frame or contact names).
  void validate(const RobotModel& model) const;
};

enum class ControlModelLibrary { Dart, Mujoco };
const char* to_string(ControlModelLibrary library);  // "dart", "mujoco"

class ControlModel {
 public:
  virtual ~ControlModel();
  ControlModel(const ControlModel&) = delete;
  ControlModel& operator=(const ControlModel&) = delete;

  const RobotModel& model() const { return *model_; }
  const ControlModelOptions& options() const { return options_; }
  virtual ControlModelLibrary library() const = 0;
  int nv() const { return 6 + model_->num_dofs; }
  int num_dofs() const { return model_->num_dofs; }

  // qdot in the contract convention (see top). q_joints [num_dofs] in RobotModel DoF order, qdot [nv].
  // Throws std::invalid_argument on wrong sizes.
  virtual void set_state(const Eigen::Isometry3d& world_from_base, const Eigen::VectorXd& q_joints,
                         const Eigen::VectorXd& qdot) = 0;
  // Reads root pose and velocity, joint state and time of a floating body of a physics::World.
  void set_state_from_world(const World& world, int body);
  double time_s() const { return time_s_; }
  void set_time(double t_s) { time_s_ = t_s; }

  // Fills every field of out for the current state. Sizes out on the first call; afterwards it does not
  // allocate (frames and contacts keep their names and order from the options).
  virtual void update(ctrl::FloatingBaseState& out) const = 0;

  // Forward dynamics without contacts: qddot [nv] (base: rad/s^2, then m/s^2 in the base frame; joints
  // rad/s^2) for joint torques tau [num_dofs] (N m), contract convention. For cross-checks.
  virtual Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& tau_Nm) const = 0;

  // Contract base twist from a World's root velocities: [R' w_world ; R' v_origin_world].
  static Eigen::Matrix<double, 6, 1> base_twist_from_world(const Eigen::Isometry3d& world_from_base,
                                                           const Eigen::Vector3d& w_world_rad_s,
                                                           const Eigen::Vector3d& v_origin_world_mps);

 protected:
  // Validates the options against the model (std::invalid_argument naming the field).
  ControlModel(std::shared_ptr<const RobotModel> model, const ControlModelOptions& options);
  void check_state_sizes(const Eigen::VectorXd& q_joints, const Eigen::VectorXd& qdot) const;

  std::shared_ptr<const RobotModel> model_;
  ControlModelOptions options_;
  double time_s_ = 0.0;

 private:
  Eigen::VectorXd scratch_q_, scratch_qd_, scratch_qdot_;
};

// The model of the given library. Throws InputError when the library cannot load the robot.
std::unique_ptr<ControlModel> make_control_model(ControlModelLibrary library, std::shared_ptr<const RobotModel> model,
                                                 const ControlModelOptions& options);

}  // namespace phd::physics
