// SPDX-License-Identifier: BSD-3-Clause
// Speed of the rod pipeline: controller evaluation, one physics step (Bullet's bare multibody step,
// through btMultiBodyDynamicsWorld, through World's direct path; the RK4 reference), time-series CSV
// writing, and the whole default rod_chirp run (4 cases x 60 s at 1 kHz, analysis and outputs included).
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>

#include "controllers/impedance.h"
#include "experiments/analysis.h"
#include "experiments/csv_stream.h"
#include "experiments/experiment.h"
#include "experiments/rod_experiment.h"
#include "experiments/rod_session.h"
#include "physics/single_dof.h"
#include "physics/world.h"

namespace {

using namespace phd;

std::vector<std::pair<double, double>> random_inputs() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 0.1);
  std::vector<std::pair<double, double>> v(1024);
  for (auto& p : v) p = {nd(rng), nd(rng)};
  return v;
}

void BM_PhdTorque(benchmark::State& state) {
  const ctrl::PhdParams p{20.0, 0.3, 0.0, 5e-4};
  const auto in = random_inputs();
  size_t i = 0;
  for (auto _ : state) {
    const auto& [dq, dqd] = in[i++ & 1023];
    benchmark::DoNotOptimize(ctrl::phd_torque(p, dq, dqd).total_Nm());
  }
}
BENCHMARK(BM_PhdTorque);

void BM_PdTorque(benchmark::State& state) {
  const ctrl::PdParams p{20.0, 0.36};
  const auto in = random_inputs();
  size_t i = 0;
  for (auto _ : state) {
    const auto& [dq, dqd] = in[i++ & 1023];
    benchmark::DoNotOptimize(ctrl::pd_torque(p, dq, dqd).total_Nm());
  }
}
BENCHMARK(BM_PdTorque);

std::shared_ptr<const physics::RobotModel> rod_model() {
  physics::UrdfLoadOptions opt;
  opt.link_mass_kg["tip"] = 0.66;
  return std::make_shared<const physics::RobotModel>(
      physics::load_urdf(std::string(PHDLAB_SOURCE_DATA_DIR) + "/assets/rod/rod.urdf", opt));
}

// One controlled step of the rod rig in Bullet through btMultiBodyDynamicsWorld (World's direct path
// off); Arg: 1 with the URDF's joint-limit constraint, 0 without.
void rod_world_step(benchmark::State& state, bool direct) {
  physics::WorldOptions wo;
  wo.direct_steps = direct;
  physics::World world(wo);
  physics::BodyOptions bo;
  bo.collisions = false;
  bo.joint_limits = state.range(0) != 0;
  world.add_body(rod_model(), bo);
  Eigen::VectorXd q(1), qd(1), tau(1);
  const ctrl::PhdParams p{20.0, 0.3, 0.0, 5e-4};
  for (auto _ : state) {
    world.joint_positions(0, q);
    world.joint_velocities(0, qd);
    tau[0] = ctrl::phd_torque(p, -q[0], -qd[0]).total_Nm();
    world.set_joint_torques(0, tau);
    world.step();
  }
  state.counters["direct_share"] = static_cast<double>(world.direct_steps()) / static_cast<double>(state.iterations());
}
void BM_BulletRodStep(benchmark::State& state) { rod_world_step(state, false); }
BENCHMARK(BM_BulletRodStep)->Arg(1)->Arg(0)->ArgName("limits")->Unit(benchmark::kMicrosecond);

// The same through World's direct path (a contact-free step run on the btMultiBody, same numbers).
void BM_BulletRodDirectStep(benchmark::State& state) { rod_world_step(state, true); }
BENCHMARK(BM_BulletRodDirectStep)->Arg(1)->Arg(0)->ArgName("limits")->Unit(benchmark::kMicrosecond);

// Bullet's bare step of the same multibody, no World and no controller: gravity, articulated-body
// accelerations, velocity and position integration, forces cleared. The floor the paths above approach.
class BareRod {
 public:
  BareRod() : world_(physics::WorldOptions{}) {
    physics::BodyOptions bo;
    bo.collisions = false;
    world_.add_body(rod_model(), bo);
  }
  void step() {
    btMultiBody& mb = *world_.native_body(0);
    const btVector3 g(0.0, 0.0, -9.81);
    mb.addJointTorque(0, -20.0 * mb.getJointPos(0) - 0.3 * mb.getJointVel(0));
    mb.addBaseForce(g * mb.getBaseMass());
    for (int j = 0; j < mb.getNumLinks(); ++j) mb.addLinkForce(j, g * mb.getLinkMass(j));
    mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(1e-3, r_, v_, m_, false, false, false);
    mb.stepPositionsMultiDof(1e-3);
    mb.clearForcesAndTorques();
  }
  double q_rad() { return world_.native_body(0)->getJointPos(0); }

 private:
  physics::World world_;
  btAlignedObjectArray<btScalar> r_;
  btAlignedObjectArray<btVector3> v_;
  btAlignedObjectArray<btMatrix3x3> m_;
};

void BM_BulletRodBareStep(benchmark::State& state) {
  BareRod rod;
  for (auto _ : state) rod.step();
  benchmark::DoNotOptimize(rod.q_rad());
}
BENCHMARK(BM_BulletRodBareStep)->Unit(benchmark::kMicrosecond);

// Setting up a World holding the rod (every case and sweep point makes its own): Bullet's collision
// configuration, dispatcher, broadphase and dynamics world, the multibody built from the model.
void BM_WorldWithRod(benchmark::State& state) {
  const auto model = rod_model();
  physics::BodyOptions bo;
  bo.collisions = false;
  for (auto _ : state) {
    physics::World world(physics::WorldOptions{});
    world.add_body(model, bo);
    benchmark::DoNotOptimize(world.native_body(0));
  }
}
BENCHMARK(BM_WorldWithRod)->Unit(benchmark::kMicrosecond);

// The FRF of one rod case (eq. 13's input): two real DFTs of a 60 s record at 1 kHz (n = 60 000), the
// ratio over the chirp band.
void BM_RodCaseFrf(benchmark::State& state) {
  std::vector<double> u(60000), y(60000);
  for (size_t i = 0; i < u.size(); ++i) {
    const double t = 1e-3 * static_cast<double>(i);
    u[i] = std::sin(2.0 * M_PI * (0.05 + 0.04 * t) * t);
    y[i] = 0.1 * std::sin(2.0 * M_PI * (0.05 + 0.04 * t) * t - 0.3);
  }
  for (auto _ : state) benchmark::DoNotOptimize(exp::compute_frf(u, y, 1e-3, 0.05, 5.0).h.size());
}
BENCHMARK(BM_RodCaseFrf)->Unit(benchmark::kMillisecond);

// One timeseries.csv row of a rod case (15 numbers) into a CsvStream buffer and the file, per row:
// the rows of rod_chirp's first case over its first 4 s, written again and again.
void BM_RodTimeseriesRow(benchmark::State& state) {
  exp::RunOptions opt;
  auto session = exp::open_rod_session(std::string(PHDLAB_SOURCE_DATA_DIR) + "/experiments/rod_chirp.toml", opt);
  std::vector<std::array<double, 15>> rows(4096);
  for (auto& row : rows) {
    session->step(1);
    const auto s = session->sample(0);
    std::copy(s.begin(), s.end(), row.begin());
  }
  const std::string path = (std::filesystem::temp_directory_path() / "phdlab_bench_row.csv").string();
  {
    exp::CsvStream csv(path, path, exp::rod_sample_channels());
    size_t i = 0;
    for (auto _ : state) csv.row(rows[i++ & 4095].data());
    csv.close();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RodTimeseriesRow)->Unit(benchmark::kMicrosecond);

void BM_Rk4RodStep(benchmark::State& state) {
  const auto model = rod_model();
  physics::Rk4SingleDof rk4(physics::single_dof_dynamics(*model, Eigen::Isometry3d::Identity(), {0, 0, -9.81}));
  const ctrl::PhdParams p{20.0, 0.3, 0.0, 5e-4};
  for (auto _ : state) {
    rk4.step(1e-3, ctrl::phd_torque(p, -rk4.q_rad, -rk4.qd_rad_s).total_Nm());
    benchmark::DoNotOptimize(rk4.q_rad);
  }
}
BENCHMARK(BM_Rk4RodStep)->Unit(benchmark::kMicrosecond);

// The whole default run, as `phdlab run rod_chirp --no-figures` does it (outputs written to a temporary
// folder). Args: outputs (0: none, 1: as shipped, time series in CSV, 2: time series in .npy), threads
// (1: the one-core figure of the issue; 2: both cores). Counter x_bare_steps: the run's wall time over
// that of its 240k bare steps (BareRod), timed just before it in the same iteration, so that the VM's
// swings in speed between spells cancel out (issue 14's target: 2 on one thread; with 2 threads the
// ratio is of the 2-thread wall time to the 1-thread bare steps).
void BM_RodChirpRun(benchmark::State& state) {
  const bool outputs = state.range(0) != 0;
  const bool npy = state.range(0) == 2;
  const std::string out = (std::filesystem::temp_directory_path() / "phdlab_bench_rod_chirp").string();
  constexpr int kSteps = 4 * 60000;  // 4 cases x 60 s at 1 kHz
  using Clock = std::chrono::steady_clock;
  double ratio_sum = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    BareRod rod;
    const auto b0 = Clock::now();
    for (int i = 0; i < kSteps; ++i) rod.step();
    benchmark::DoNotOptimize(rod.q_rad());
    const double bare_s = std::chrono::duration<double>(Clock::now() - b0).count();
    state.ResumeTiming();
    const auto r0 = Clock::now();
    exp::RunOptions opt;
    opt.out_dir = out;
    opt.progress = false;
    opt.figures = false;
    opt.write_outputs = outputs;
    opt.jobs = static_cast<int>(state.range(1));
    if (npy) opt.overrides.push_back("output.timeseries_format = \"npy\"");
    benchmark::DoNotOptimize(exp::run_experiment("rod_chirp", opt).summary.size());
    ratio_sum += std::chrono::duration<double>(Clock::now() - r0).count() / bare_s;
  }
  state.counters["x_bare_steps"] = ratio_sum / static_cast<double>(state.iterations());
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_RodChirpRun)
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({0, 1})
    ->Args({1, 2})
    ->ArgNames({"outputs", "threads"})
    ->Unit(benchmark::kSecond)
    ->Iterations(3)
    ->UseRealTime();

}  // namespace
