// SPDX-License-Identifier: BSD-3-Clause
// DRACO-like biped: cost of one 1 ms step under plain joint PD in Bullet (physics::World, 10 solver
// iterations), DART (its own world, LCP contacts) and MuJoCo (generated MJCF), standing on both line
// feet; and the cost of the whole-body-control model update (World state -> FloatingBaseState).
//   build/bin/phdlab_bench --benchmark_filter=Draco
// Each benchmark re-places the robot in the nominal stance every 500 steps (the reset is timed too).
#include <benchmark/benchmark.h>

#include <memory>

#include "physics/control_model.h"
#include "physics/dart_world.h"
#include "physics/draco_robot.h"
#include "physics/mujoco_world.h"
#include "physics/world.h"
#include "tests/bench/draco_bench_util.h"

namespace phd::physics {
namespace {

const std::string kUrdf = bench::draco_urdf();
constexpr int kResetEvery = bench::kDracoResetEvery;
using Pd = bench::DracoJointPd;

void BM_DracoBulletStep(benchmark::State& state) {
  bench::DracoBareBullet bare;
  for (auto _ : state) bare.step();
  state.counters["contacts"] = static_cast<double>(bare.contacts());
}
BENCHMARK(BM_DracoBulletStep)->Unit(benchmark::kMicrosecond);

// The same robot under the same joint PD in a peer engine's own world (DART, MuJoCo).
template <class PeerWorld>
void BM_DracoPeerStep(benchmark::State& state) {
  auto model = draco::load(kUrdf, false);
  Pd pd(*model);
  const Eigen::Isometry3d root = draco::standing_root_pose(*model, pd.q0);
  PeerWorld world(model, {.dt_s = 1e-3, .ground_friction = 0.7, .armature_kgm2 = draco::armature_kgm2(*model)});
  int k = 0;
  for (auto _ : state) {
    if (k++ % kResetEvery == 0) world.set_state(root, pd.q0);
    world.joint_positions(pd.q);
    world.joint_velocities(pd.qd);
    world.set_joint_torques(pd.torques());
    world.step();
  }
  state.counters["contacts"] = world.num_contacts();
}
BENCHMARK_TEMPLATE(BM_DracoPeerStep, DartWorld)->Name("BM_DracoDartStep")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_DracoPeerStep, MujocoWorld)->Name("BM_DracoMujocoStep")->Unit(benchmark::kMicrosecond);

// The WBC's model update in DART and in MuJoCo (physics/control_model.h): set a state, then M, h, COM,
// 3 task frames, 4 contact points. The states are a recorded closed-loop trajectory replayed in turn: DART
// skips its recursions when a state is set twice, so a fixed state would time a cache hit.
void BM_DracoModelUpdate(benchmark::State& state, ControlModelLibrary library) {
  bench::DracoBareBullet bare;  // the joint-PD robot, placed in its stance (root and joints)
  const auto cmodel = make_control_model(library, bare.model(), draco::control_model_options(*bare.model()));
  ControlModel& m = *cmodel;
  struct Sample {
    Eigen::Isometry3d T;
    Eigen::VectorXd q, qdot;
  };
  std::vector<Sample> states;
  for (int i = 0; i < 256; ++i) {  // states with some motion
    bare.step();
    m.set_state_from_world(bare.world(), bare.body());
    ctrl::FloatingBaseState tmp;
    m.update(tmp);
    states.push_back({tmp.world_from_base, tmp.q_joints, tmp.qdot});
    if (!(tmp.q_joints.cwiseAbs().maxCoeff() < 3.0 && tmp.qdot.cwiseAbs().maxCoeff() < 50.0)) {
      state.SkipWithError("the recorded DRACO trajectory diverged");
      return;
    }
  }
  ctrl::FloatingBaseState st;
  m.update(st);
  std::size_t k = 0;
  for (auto _ : state) {
    const Sample& s = states[k++ % states.size()];
    m.set_state(s.T, s.q, s.qdot);
    m.update(st);
    benchmark::DoNotOptimize(st.M.data());
  }
}
BENCHMARK_CAPTURE(BM_DracoModelUpdate, dart, ControlModelLibrary::Dart)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DracoModelUpdate, mujoco, ControlModelLibrary::Mujoco)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace phd::physics
