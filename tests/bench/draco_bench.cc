// SPDX-License-Identifier: BSD-3-Clause
// DRACO whole-body control: cost of one controller tick (ControlModel::set_state_from_world + update,
// then WholeBodyController::update: KinWBC, eq. 21/23, the QP of eq. 15-22, the low level of eq. 25)
// and the real-time factor of the shipped draco_stand experiment (Bullet + model + controller at 1 kHz).
//   build/bin/phdlab_bench --benchmark_filter=DracoWbc
// The tick is timed at the standing state (the robot settled for 0.5 s under the same controller), so
// the QP's active set is the one it has while balancing.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>

#include "controllers/whole_body_controller.h"
#include "experiments/config.h"
#include "experiments/draco_experiment.h"
#include "experiments/experiment.h"
#include "physics/control_model.h"
#include "physics/draco_robot.h"
#include "physics/world.h"
#include "tests/bench/draco_bench_util.h"

namespace phd::exp {
namespace {

// WbcParams of a shipped draco_stand controller, as the experiment builds them.
ctrl::WbcParams stand_params(const std::string& controller) {
  Config c = Config::load_file(resolve_experiment("draco_stand"));
  c.get_string("name");
  const DracoSpec spec = read_draco_spec(c);
  for (const DracoCase& dc : spec.cases) {
    if (dc.controller == controller) return dc.wbc;
  }
  throw std::runtime_error("no controller " + controller);
}

void BM_DracoWbcTick(benchmark::State& state, const std::string& controller, bool step,
                     physics::ControlModelLibrary library = physics::ControlModelLibrary::Mujoco) {
  namespace dr = physics::draco;
  auto model = dr::load(std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + dr::kUrdfPath, false);
  const Eigen::VectorXd q0 = dr::nominal_joint_positions(*model);
  physics::World world({.dt_s = 1e-3, .solver_iterations = 10, .ground_plane = true, .ground_friction = 0.7});
  const int body = world.add_body(model, dr::body_options(*model, dr::standing_root_pose(*model, q0)));
  world.set_joint_state(body, q0, Eigen::VectorXd::Zero(model->num_dofs));
  const auto cmodel = physics::make_control_model(library, model, dr::control_model_options(*model));
  physics::ControlModel& cm = *cmodel;
  ctrl::WholeBodyController wbc(stand_params(controller), model->num_dofs);
  ctrl::FloatingBaseState st;
  cm.set_state_from_world(world, body);
  cm.update(st);
  ctrl::WbcReferences refs;
  refs.com_position_m = st.com_world_m;
  refs.torso_orientation = Eigen::Quaterniond(st.frames[0].world_from_frame.linear());
  refs.posture_rad = q0;
  for (int i = 0; i < 500; ++i) {  // settle
    cm.set_state_from_world(world, body);
    cm.update(st);
    world.set_joint_torques(body, wbc.update(st, refs).tau_act_Nm);
    world.step();
  }
  // Without stepping, the tick replays 1 s of recorded closed-loop states: DART skips its recursions when
  // a state is set twice, so a fixed state would time a cache hit.
  struct Sample {
    Eigen::Isometry3d T;
    Eigen::VectorXd q, qdot;
  };
  std::vector<Sample> recorded;
  if (!step) {
    for (int i = 0; i < 1000; ++i) {
      cm.set_state_from_world(world, body);
      cm.update(st);
      recorded.push_back({st.world_from_base, st.q_joints, st.qdot});
      world.set_joint_torques(body, wbc.update(st, refs).tau_act_Nm);
      world.step();
    }
  }
  double qp_s = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    if (step) {
      cm.set_state_from_world(world, body);
    } else {
      const Sample& s = recorded[k++ % recorded.size()];
      cm.set_state(s.T, s.q, s.qdot);
    }
    cm.update(st);
    const ctrl::WbcOutput& out = wbc.update(st, refs);
    qp_s += out.qp_solve_time_s;
    benchmark::DoNotOptimize(out.tau_act_Nm.data());
    if (step) {  // the whole closed-loop tick: the state changes every iteration, as in the experiment
      world.set_joint_torques(body, out.tau_act_Nm);
      world.step();
    }
  }
  state.counters["qp_us"] = benchmark::Counter(qp_s * 1e6 / state.iterations());
  state.counters["qp_failures"] = static_cast<double>(wbc.output().qp_failures_total);
}
// Controller tick alone (model update + WBC) over recorded standing states.
BENCHMARK_CAPTURE(BM_DracoWbcTick, pd_pd, std::string("pd_pd"), false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DracoWbcTick, phd_phd, std::string("phd_phd"), false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DracoWbcTick, pd_mdd, std::string("pd_mdd"), false)->Unit(benchmark::kMicrosecond);
// The same with DART as the model (robot.control_model = "dart").
BENCHMARK_CAPTURE(BM_DracoWbcTick, phd_phd_dart_model, std::string("phd_phd"), false, physics::ControlModelLibrary::Dart)
    ->Unit(benchmark::kMicrosecond);
// Closed loop: model update + WBC + Bullet step (compare with BM_DracoBulletStep for the step alone).
BENCHMARK_CAPTURE(BM_DracoWbcTick, pd_pd_with_bullet_step, std::string("pd_pd"), true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DracoWbcTick, phd_phd_with_bullet_step, std::string("phd_phd"), true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DracoWbcTick, pd_mdd_with_bullet_step, std::string("pd_mdd"), true)->Unit(benchmark::kMicrosecond);

// Real-time factor of draco_stand as shipped (one controller, its 30 s of simulated time, set-up
// included, no outputs written), on one thread.
void BM_DracoWbcStandRealTime(benchmark::State& state, const std::string& controller) {
  RunOptions opt;
  opt.progress = false;
  opt.write_outputs = false;
  opt.jobs = 1;
  const double sim_s = 30.0;
  opt.overrides = {"sim.duration_s=" + std::to_string(sim_s), "cases.controllers=[\"" + controller + "\"]"};
  double wall = 0.0;
  int runs = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    RunOutcome r = run_experiment("draco_stand", opt);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    runs += static_cast<int>(r.summary["cases"].size());
    benchmark::DoNotOptimize(r.summary);
  }
  state.counters["real_time_factor"] = runs * sim_s / wall;
  state.counters["us_per_tick"] = wall / (runs * sim_s / 1e-3) * 1e6;
  // The machine's speed at this moment (the VM's drifts): Bullet's bare step of the robot, timed right
  // after the run (the DRACO issue's reference: about 29 us).
  bench::DracoBareBullet bare;
  bare.time_us(200);
  state.counters["bullet_bare_step_us"] = bare.time_us(3000);
}
BENCHMARK_CAPTURE(BM_DracoWbcStandRealTime, phd_phd, std::string("phd_phd"))
    ->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DracoWbcStandRealTime, pd_pd, std::string("pd_pd"))
    ->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DracoWbcStandRealTime, pd_mdd, std::string("pd_mdd"))
    ->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace phd::exp
