// Speed of the rod pipeline: controller evaluation, one physics step (Bullet and the RK4 reference),
// and the whole default rod_chirp run (4 cases x 60 s at 1 kHz, analysis and outputs included).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "controllers/impedance.h"
#include "experiments/experiment.h"
#include "experiments/rod_experiment.h"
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

// One controlled step of the rod rig in Bullet; Arg: 1 with the URDF's joint-limit constraint, 0 without.
void BM_BulletRodStep(benchmark::State& state) {
  physics::World world({});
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
}
BENCHMARK(BM_BulletRodStep)->Arg(1)->Arg(0)->ArgName("limits")->Unit(benchmark::kMicrosecond);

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

// The whole default run, as `phdlab run rod_chirp` does it (outputs written to a temporary folder).
void BM_RodChirpRun(benchmark::State& state) {
  const bool outputs = state.range(0) != 0;
  const std::string out = (std::filesystem::temp_directory_path() / "phdlab_bench_rod_chirp").string();
  for (auto _ : state) {
    exp::RunOptions opt;
    opt.out_dir = out;
    opt.progress = false;
    opt.figures = false;
    opt.write_outputs = outputs;
    benchmark::DoNotOptimize(exp::run_experiment("rod_chirp", opt).summary.size());
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_RodChirpRun)->Arg(1)->Arg(0)->ArgName("outputs")->Unit(benchmark::kSecond)->Iterations(3);

}  // namespace

