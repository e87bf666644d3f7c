// PHD Lab's DRACO-like biped (assets/draco/draco.urdf): the quantities a URDF cannot carry.
//
// Frames: all link frames are parallel at q = 0 (our ankle frame is not pitched), so a foot is flat
// when hip_pitch + knee + ankle = 0 with hip roll 0 and a level torso. q = 0 is a straight-legged stance.
// Nominal stance per leg (hip yaw, roll, pitch, knee, ankle) = (0, 0, p, 1.6, -(p + 1.6)) with flat feet,
// level torso and the hip pitch p chosen so that the COM is over the midpoint of the sole centres
// (p = -0.8 as in the public figures would put the COM 7.5 cm ahead of the sole centres, beyond the toes:
// the thighs and shanks carry their mass forward of the hip-ankle line). COM height then about 0.64 m.
//
// Armature (reflected rotor inertia, rotor inertia x gear ratio^2), per DoF:
//   hip yaw, hip roll, hip pitch, knee: 0.02 kg m^2  (a ~2e-5 kg m^2 rotor behind a ~30:1 reduction)
//   ankle:                               0.005 kg m^2 (a ~5e-6 kg m^2 rotor, 30:1; about 3x the foot's own
//                                        0.0016 kg m^2 about the ankle axis)
// The ankle value is what keeps joint PD (or damping) at a 1 ms step stable on the 0.4 kg foot in the air:
// the explicit damping torque -kd qd is stable for kd dt / I < 2, so kd up to ~13 N m s/rad at the ankle
// (I = 0.0066 kg m^2) instead of ~3 without armature; hips and knees carry > 0.05 kg m^2 of link inertia.
//
// Contact points (foot frame): toe (0.08, 0, -0.074), heel (-0.05, 0, -0.074), the lowest points of the
// collision spheres (radius 0.01 m). Task frames: "torso" (torso link frame), "left_foot"/"right_foot"
// (foot frame moved to the sole centre (0.015, 0, -0.074), same orientation).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "physics/control_model.h"
#include "physics/robot_model.h"
#include "physics/world.h"

namespace phd::physics::draco {

inline constexpr const char* kUrdfPath = "assets/draco/draco.urdf";  // relative to the data directory
inline constexpr double kSoleDepth_m = 0.074;       // sole plane below the ankle axis
inline constexpr double kToeX_m = 0.08;
inline constexpr double kHeelX_m = -0.05;
inline constexpr double kNominalKnee_rad = 1.6;
inline constexpr double kHipArmature_kgm2 = 0.02;   // hip yaw, roll, pitch and knee
inline constexpr double kAnkleArmature_kgm2 = 0.005;

// Loads the URDF and checks it is the DRACO layout (10 DoFs, the joint names below). Throws InputError.
std::shared_ptr<const RobotModel> load(const std::string& urdf_path, bool load_meshes = true);

// Joint names per leg in chain order, e.g. leg_joint_names("l") = l_hip_yaw ... l_ankle.
std::vector<std::string> leg_joint_names(const std::string& side);

// [num_dofs] armature per DoF in model DoF order (values above).
std::vector<double> armature_kgm2(const RobotModel& model);

// [num_dofs] nominal stance (see top) for a knee bend: both legs (0, 0, p, knee, -(p + knee)), flat feet,
// COM over the midpoint of the sole centres (p by bisection, to 1e-15 rad). Throws InputError if none.
Eigen::VectorXd nominal_joint_positions(const RobotModel& model, double knee_rad = kNominalKnee_rad);
// COM (world) when q stands on the ground by standing_root_pose(): x, y relative to the feet midpoint.
Eigen::Vector3d com_over_feet(const RobotModel& model, const Eigen::VectorXd& q);

// Torso pose (level, yaw 0) that puts the midpoint of the two sole centres at (x, y) = (0, 0) and the
// lowest toe or heel point at z = clearance_m (0: touching the ground). For flat feet (the nominal stance)
// all four points touch.
Eigen::Isometry3d standing_root_pose(const RobotModel& model, const Eigen::VectorXd& q, double clearance_m = 0.0);

// Toe and heel points: left_toe, left_heel, right_toe, right_heel.
std::vector<ContactPointSpec> contact_points();
// torso, left_foot, right_foot.
std::vector<TaskFrameSpec> task_frames();

// Model options for the WBC: armature as World uses it, the frames and contact points above.
ControlModelOptions control_model_options(const RobotModel& model);
// World body options: floating base at world_from_root, armature, foot colliders, joint limits.
BodyOptions body_options(const RobotModel& model, const Eigen::Isometry3d& world_from_root);

}  // namespace phd::physics::draco
