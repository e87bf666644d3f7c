// SPDX-License-Identifier: BSD-3-Clause
// Whole-body controller timings at DRACO's size: nv = 16 (6 + 10 joints), 4 contact points (toe and
// heel of two line feet, J_c 12 x 16 of rank 10) -> a QP of 40 variables, 18 equalities, 44
// inequalities. Random but consistent model (the control model's update is measured separately).
// Arg 0: the 40-variable QP of the brief; Arg 1: eliminate_contact_accelerations (28 variables).
//   build/bin/phdlab_bench --benchmark_filter=Wbc
// Targets: QP solve < 30 us median, whole tick (KinWBC + DynWBC build + solve) < 100 us with the model.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>

#include "controllers/dyn_wbc.h"
#include "controllers/kin_wbc.h"
#include "controllers/qp_solver.h"
#include "controllers/whole_body_controller.h"

namespace phd::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd gauss(std::mt19937_64& rng, int r, int c, double scale = 1.0) {
  std::normal_distribution<double> g(0.0, scale);
  MatrixXd m(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) m(i, j) = g(rng);
  return m;
}

// Standing-like state: 36 kg robot's weight split on four points (h = J_c' F0 + noise).
FloatingBaseState draco_sized_state(unsigned seed) {
  std::mt19937_64 rng(seed);
  const int n = 10, nv = 16;
  FloatingBaseState s;
  s.q_joints = gauss(rng, n, 1, 0.3);
  s.qdot = gauss(rng, nv, 1, 0.1);
  const MatrixXd A = gauss(rng, nv, nv);
  s.M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
  s.M.topLeftCorner<3, 3>() += 36.0 * Eigen::Matrix3d::Identity();
  const char* names[4] = {"left_toe", "left_heel", "right_toe", "right_heel"};
  MatrixXd Jc(12, nv);
  for (int foot = 0; foot < 2; ++foot) {
    const MatrixXd Jb = gauss(rng, 6, nv, 0.5);
    for (int pt = 0; pt < 2; ++pt) {
      const Eigen::Vector3d r(pt == 0 ? 0.08 : -0.05, 0.0, -0.074);
      Eigen::Matrix3d rx;
      rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
      PointJacobian p;
      p.name = names[2 * foot + pt];
      p.J = Jb.bottomRows(3) - rx * Jb.topRows(3);
      p.Jdot_qdot = gauss(rng, 3, 1, 0.05);
      Jc.middleRows(6 * foot + 3 * pt, 3) = p.J;
      s.contacts.push_back(p);
    }
  }
  VectorXd F0 = VectorXd::Zero(12);
  for (int c = 0; c < 4; ++c) F0[3 * c + 2] = 36.21 * 9.81 / 4.0;
  s.h = Jc.transpose() * F0 + gauss(rng, nv, 1, 2.0);
  s.J_com = gauss(rng, 3, nv, 0.3);
  s.com_world_m = Eigen::Vector3d(0.0, 0.0, 0.68);
  s.com_velocity_mps = s.J_com * s.qdot;
  return s;
}

WbcReferences draco_refs(const FloatingBaseState& s) {
  WbcReferences r;
  r.com_position_m = s.com_world_m + Eigen::Vector3d(0.0, 0.0, 0.01);
  r.torso_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));
  r.posture_rad = s.q_joints + VectorXd::Constant(10, 0.02);
  return r;
}

void BM_WbcQpSolveOnly(benchmark::State& st) {
  const FloatingBaseState s = draco_sized_state(1);
  DynWbcParams p;
  p.eliminate_contact_accelerations = st.range(0) != 0;  // 0: 40 variables, 1: 28
  DynWbc dyn(p);
  dyn.solve(s, VectorXd::Zero(16));
  const QpProblem qp = dyn.problem();
  QpSolver solver;
  QpResult res;
  solver.solve(qp, res);
  for (auto _ : st) {
    solver.solve(qp, res);
    benchmark::DoNotOptimize(res.x.data());
  }
  st.counters["iterations"] = res.iterations;
  st.counters["active"] = res.active_constraints;
  st.counters["optimal"] = res.status == QpStatus::Optimal;
}

void BM_WbcDynBuildAndSolve(benchmark::State& st) {
  const FloatingBaseState s = draco_sized_state(2);
  std::mt19937_64 rng(3);
  const VectorXd qdd = gauss(rng, 16, 1, 0.5);
  DynWbcParams p;
  p.eliminate_contact_accelerations = st.range(0) != 0;
  DynWbc dyn(p);
  dyn.solve(s, qdd);
  for (auto _ : st) benchmark::DoNotOptimize(dyn.solve(s, qdd).tau_wbc_Nm.data());
  st.counters["iterations"] = dyn.result().iterations;
  st.counters["active"] = dyn.result().active_constraints;
  st.counters["optimal"] = dyn.result().status == QpStatus::Optimal;
}

void tick(benchmark::State& st, JointLawType acc, JointLawType ll) {
  const FloatingBaseState s = draco_sized_state(4);
  const WbcReferences r = draco_refs(s);
  WbcParams p = WbcParams::defaults(10);
  p.dyn.eliminate_contact_accelerations = st.range(0) != 0;
  if (acc == JointLawType::Phd) p.acceleration_law = JointLawParams::uniform_phd(10, PhdParams{140.0, 0.3, 0.0, 0.05});
  if (ll == JointLawType::Phd) p.torque_law = JointLawParams::uniform_phd(10, PhdParams{140.0, 0.3, 0.0, 0.05});
  if (ll == JointLawType::MassDependentDamping) p.torque_law.type = JointLawType::MassDependentDamping;
  WholeBodyController wbc(p, 10);
  wbc.update(s, r);
  for (auto _ : st) benchmark::DoNotOptimize(wbc.update(s, r).tau_act_Nm.data());
  st.counters["qp_iterations"] = wbc.output().qp_iterations;
  st.counters["optimal"] = wbc.output().qp_status == QpStatus::Optimal;
}

void BM_WbcTickPdPd(benchmark::State& st) { tick(st, JointLawType::Pd, JointLawType::Pd); }
void BM_WbcTickPhdPhd(benchmark::State& st) { tick(st, JointLawType::Phd, JointLawType::Phd); }
void BM_WbcTickPdMassDependentDamping(benchmark::State& st) {
  tick(st, JointLawType::Pd, JointLawType::MassDependentDamping);
}

void BM_WbcKinOnly(benchmark::State& st) {
  const FloatingBaseState s = draco_sized_state(5);
  std::mt19937_64 rng(6);
  MatrixXd Jc(12, 16);
  VectorXd Jdq(12);
  for (int c = 0; c < 4; ++c) {
    Jc.middleRows(3 * c, 3) = s.contacts[c].J;
    Jdq.segment<3>(3 * c) = s.contacts[c].Jdot_qdot;
  }
  MatrixXd post = MatrixXd::Zero(10, 16);
  post.rightCols(10).setIdentity();
  std::vector<KinTask> tasks{
      {"com", s.J_com, VectorXd::Zero(3), gauss(rng, 3, 1, 0.01), VectorXd::Zero(3), VectorXd::Zero(3)},
      {"torso", gauss(rng, 3, 16), VectorXd::Zero(3), gauss(rng, 3, 1, 0.01), VectorXd::Zero(3), VectorXd::Zero(3)},
      {"posture", post, VectorXd::Zero(10), gauss(rng, 10, 1, 0.01), VectorXd::Zero(10), VectorXd::Zero(10)}};
  KinWbc kin;
  KinWbcResult out;
  const VectorXd dq0 = VectorXd::Zero(16);
  kin.compute(Jc, Jdq, s.qdot, tasks, dq0, out);
  for (auto _ : st) {
    kin.compute(Jc, Jdq, s.qdot, tasks, dq0, out);
    benchmark::DoNotOptimize(out.qdd.data());
  }
}

BENCHMARK(BM_WbcQpSolveOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_WbcDynBuildAndSolve)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_WbcKinOnly)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_WbcTickPdPd)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_WbcTickPhdPhd)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_WbcTickPdMassDependentDamping)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace phd::ctrl
