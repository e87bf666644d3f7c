// SPDX-License-Identifier: BSD-3-Clause
// A biped for the whole-body controller (the DRACO experiments): the quantities a URDF cannot carry, as a
// layout read from the experiment file ([robot.joints], [robot.left_foot], ...; experiments/draco_keys.cc).
// The shipped values are PHD Lab's DRACO-like biped (assets/draco/draco.urdf); any URDF with two legs of five
// revolute joints (hip yaw, hip roll, hip pitch, knee, ankle from the torso down) fits.
//
// Layout: a joint name per role and side, the torso link (the floating base: the URDF's root link) and a
// foot link per side. Nothing is assumed about the URDF's frames.
//
// Line feet: per foot a toe and a heel point (foot link frame) and the sole's upward unit normal. Given
// explicitly, or from the foot link's collision geometry: the bounding box (in the foot link's axes) of its
// boxes, cylinders, spheres and meshes; the sole normal is the box's thinnest axis, on the side farther
// from the link origin (the ankle); toe and heel are the ends of its longest axis on the sole face, centred
// across it (the toe the end farther from the ankle); for a foot of spheres only, the lowest points of the two
// outermost spheres along that axis. The sole frame ("left_foot"/"right_foot" task frame)
// sits at the toe-heel midpoint, z along the sole normal, x from heel to toe.
//
// Nominal stance for a knee bend (inverse kinematics over the model, not frame conventions): torso level,
// yaw 0; per leg the knee at the given bend (or the bend giving a torso height), the hip pitch p the same on both legs and chosen (bisection)
// so that the COM is over the midpoint of the sole centres, and hip yaw, hip roll and ankle solved by
// Newton steps on the sole's orientation so that both soles are flat (level, yawed as the torso). Newton
// starts from (0, 0, -(p + knee)): for a URDF whose link frames are parallel at q = 0 (the shipped one) that
// is already the solution and no step is taken. Joint positions outside the URDF limits are an InputError.
//
// Armature (reflected rotor inertia, rotor inertia x gear ratio^2), per joint role. Shipped values:
//   hip yaw, hip roll, hip pitch, knee: 0.02 kg m^2  (a ~2e-5 kg m^2 rotor behind a ~30:1 reduction)
//   ankle:                               0.005 kg m^2 (a ~5e-6 kg m^2 rotor, 30:1; about 3x the foot's own
//                                        0.0016 kg m^2 about the ankle axis)
// The ankle value is what keeps joint PD (or damping) at a 1 ms step stable on the 0.4 kg foot in the air:
// the explicit damping torque -kd qd is stable for kd dt / I < 2, so kd up to ~13 N m s/rad at the ankle
// (I = 0.0066 kg m^2) instead of ~3 without armature; hips and knees carry > 0.05 kg m^2 of link inertia.
//
// Shipped contact points (foot frame): toe (0.08, 0, -0.074), heel (-0.05, 0, -0.074), the lowest points of
// the collision spheres (radius 0.01 m); sole normal (0, 0, 1). With the stance above (knee 1.6 rad) the hip
// pitch is about -0.95 rad and the COM about 0.65 m high.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "physics/control_model.h"
#include "physics/robot_model.h"
#include "physics/world.h"

namespace phd::physics::draco {

inline constexpr const char* kUrdfPath = "assets/draco/draco.urdf";  // relative to the data directory
inline constexpr double kSoleDepth_m = 0.074;       // shipped: sole plane below the ankle axis
inline constexpr double kToeX_m = 0.08;             // shipped toe, foot frame x
inline constexpr double kHeelX_m = -0.05;           // shipped heel, foot frame x
inline constexpr double kNominalKnee_rad = 1.6;
inline constexpr double kKneeRange_rad[2] = {0.2, 2.1};  // knee bends of the nominal stance
inline constexpr double kHipArmature_kgm2 = 0.02;   // shipped: hip yaw, roll, pitch and knee
inline constexpr double kAnkleArmature_kgm2 = 0.005;

inline constexpr int kLegJoints = 5;
enum Side { kLeft = 0, kRight = 1 };
// Joint roles in chain order: hip_yaw, hip_roll, hip_pitch, knee, ankle.
const std::array<std::string, kLegJoints>& joint_roles();
const char* side_name(int side);  // "left", "right"

// Line foot in the foot link frame.
struct FootSpec {
  std::string link;
  std::optional<Eigen::Vector3d> toe_m, heel_m;  // unset: from the collision geometry
  std::optional<Eigen::Vector3d> sole_normal;    // upward, any length > 0; unset: from the collision geometry
};

// The layout as configured (names, armature, optional foot points). Defaults: the shipped biped.
struct LayoutSpec {
  std::array<std::array<std::string, kLegJoints>, 2> joints{
      {{"l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle"},
       {"r_hip_yaw", "r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle"}}};  // [side][role]
  std::string torso = "torso";
  std::array<FootSpec, 2> feet{{{"l_foot", Eigen::Vector3d(kToeX_m, 0.0, -kSoleDepth_m),
                                 Eigen::Vector3d(kHeelX_m, 0.0, -kSoleDepth_m), Eigen::Vector3d::UnitZ()},
                                {"r_foot", Eigen::Vector3d(kToeX_m, 0.0, -kSoleDepth_m),
                                 Eigen::Vector3d(kHeelX_m, 0.0, -kSoleDepth_m), Eigen::Vector3d::UnitZ()}}};
  std::array<double, kLegJoints> armature_kgm2{kHipArmature_kgm2, kHipArmature_kgm2, kHipArmature_kgm2,
                                              kHipArmature_kgm2, kAnkleArmature_kgm2};
};

// A foot resolved: points and frame in the foot link frame.
struct Foot {
  std::string link;
  Eigen::Vector3d toe_m = Eigen::Vector3d::Zero(), heel_m = Eigen::Vector3d::Zero();
  Eigen::Isometry3d link_from_sole = Eigen::Isometry3d::Identity();  // origin: toe-heel midpoint
};

// The layout checked against a model, feet resolved.
struct Layout {
  std::array<std::array<std::string, kLegJoints>, 2> joints;
  std::string torso;
  std::array<Foot, 2> feet;
  std::array<double, kLegJoints> armature_kgm2{};
};

// Checks that the model fits the layout (torso = root link; per side the movable joints from the torso to
// the foot are exactly the five role joints in order, each revolute or continuous; no other movable joint)
// and resolves the feet. Throws InputError naming what is missing.
Layout resolve_layout(const RobotModel& model, const LayoutSpec& spec = {});
// The shipped layout (explicit feet, no model needed).
const Layout& shipped_layout();

// Loads the URDF (with `options`: repair, package path, data roots; load_meshes set here) and checks it
// against the layout. Throws InputError.
std::shared_ptr<const RobotModel> load(const std::string& urdf_path, const LayoutSpec& spec, bool load_meshes,
                                       const UrdfLoadOptions& options = {});
std::shared_ptr<const RobotModel> load(const std::string& urdf_path, bool load_meshes = true);  // shipped layout

// Joint names of one leg in chain order, e.g. leg_joint_names("l") = l_hip_yaw ... l_ankle ("l" or "r").
std::vector<std::string> leg_joint_names(const std::string& side, const Layout& layout = shipped_layout());

// [num_dofs] role 0..4 of each DoF (hip_yaw ... ankle). Throws InputError for a DoF outside the layout.
std::vector<int> role_of_dof(const RobotModel& model, const Layout& layout = shipped_layout());

// [num_dofs] armature per DoF in model DoF order, by role.
std::vector<double> armature_kgm2(const RobotModel& model, const Layout& layout = shipped_layout());

// [num_dofs] nominal stance (see top) for a knee bend. Throws InputError when there is none or it is
// outside the joint limits.
Eigen::VectorXd nominal_joint_positions(const RobotModel& model, double knee_rad = kNominalKnee_rad,
                                        const Layout& layout = shipped_layout());
// The knee bend (in kKneeRange_rad) whose nominal stance puts the torso link origin torso_height_m above the
// ground (bisection: the torso sinks as the knee bends). Throws InputError when out of reach. Joint limits are
// checked by nominal_joint_positions at that knee.
double knee_for_torso_height(const RobotModel& model, double torso_height_m, const Layout& layout = shipped_layout());
// COM (world) when q stands on the ground by standing_root_pose(): x, y relative to the feet midpoint.
Eigen::Vector3d com_over_feet(const RobotModel& model, const Eigen::VectorXd& q, const Layout& layout = shipped_layout());

// Torso pose (level, yaw 0) that puts the midpoint of the two sole centres at (x, y) = (0, 0) and the
// lowest toe or heel point at z = clearance_m (0: touching the ground). For flat feet (the nominal stance)
// all four points touch.
Eigen::Isometry3d standing_root_pose(const RobotModel& model, const Eigen::VectorXd& q, double clearance_m = 0.0,
                                     const Layout& layout = shipped_layout());

// Toe and heel points: left_toe, left_heel, right_toe, right_heel.
std::vector<ContactPointSpec> contact_points(const Layout& layout = shipped_layout());
// torso, left_foot, right_foot (the sole frames).
std::vector<TaskFrameSpec> task_frames(const Layout& layout = shipped_layout());

// Model options for the WBC: armature as World uses it, the frames and contact points above.
ControlModelOptions control_model_options(const RobotModel& model, const Layout& layout = shipped_layout());
// World body options: floating base at world_from_root, armature, foot colliders, joint limits.
BodyOptions body_options(const RobotModel& model, const Eigen::Isometry3d& world_from_root,
                         const Layout& layout = shipped_layout());

}  // namespace phd::physics::draco
