// SPDX-License-Identifier: BSD-3-Clause
// Benchmarks of the Goldfarb-Idnani solver (controllers/qp_solver.h), against ALGLIB's dense IPM.
//  - BM_QpGoldfarbIdnani: each iteration solves the next of 64 independent random feasible
//    problems (same generator as the tests), cold.
//  - BM_QpTickSequence: a control-loop-like sequence of 256 slowly varying problems (each tick
//    perturbs H, f, b_eq, b_in by ~1e-3 relative, a random walk), solved cold (arg 3 = 0) or
//    warm-started from the previous tick's active set (arg 3 = 1). Sizes of DynWbc at DRACO's
//    (controllers/dyn_wbc.h): 40 variables, 18 equalities, 44 inequalities (default form) and
//    28 variables, 6 equalities, 44 inequalities (eliminate_contact_accelerations).
// Figures are per solve; the median over repetitions is reported.
//
//   phdlab_bench --benchmark_filter=Qp
#include <benchmark/benchmark.h>
#include <optimization.h>

#include <cmath>
#include <random>
#include <vector>

#include "controllers/qp_solver.h"

namespace phd::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Strictly convex, feasible by construction (x0 satisfies all rows; 30% of the slacks are 0).
QpProblem bench_problem(std::mt19937_64& rng, int n, int m_eq, int m_in) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto gauss = [&](int r, int c) {
    MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = g(rng);
    return m;
  };
  QpProblem p;
  const MatrixXd M = gauss(n, n);
  p.H = M * M.transpose() / n + 0.1 * MatrixXd::Identity(n, n);
  p.f = 3.0 * gauss(n, 1);
  const VectorXd x0 = gauss(n, 1);
  p.A_eq = gauss(m_eq, n);
  p.b_eq = p.A_eq * x0;
  p.A_in = gauss(m_in, n);
  VectorXd slack(m_in);
  for (int i = 0; i < m_in; ++i) slack[i] = uni(rng) < 0.3 ? 0.0 : uni(rng);
  p.b_in = p.A_in * x0 - slack;
  return p;
}

std::vector<QpProblem> bench_problems(int n, int m_eq, int m_in) {
  std::mt19937_64 rng(42);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 64; ++i) problems.push_back(bench_problem(rng, n, m_eq, m_in));
  return problems;
}

// Ticks of a slowly varying problem: a random walk of relative step `rel` on H (symmetric,
// stays positive definite), f, b_eq and b_in, starting from bench_problem.
std::vector<QpProblem> tick_sequence(int n, int m_eq, int m_in, int ticks, double rel) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<QpProblem> seq;
  seq.push_back(bench_problem(rng, n, m_eq, m_in));
  for (int t = 1; t < ticks; ++t) {
    QpProblem p = seq.back();
    MatrixXd E(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) E(i, j) = g(rng);
    p.H += (rel / std::sqrt(2.0 * n)) * (E + E.transpose()).cwiseProduct(p.H.cwiseAbs());
    p.H = 0.5 * (p.H + p.H.transpose());
    for (int i = 0; i < n; ++i) p.f[i] += rel * (std::abs(p.f[i]) + 0.1) * g(rng);
    for (int i = 0; i < m_eq; ++i) p.b_eq[i] += rel * (std::abs(p.b_eq[i]) + 0.1) * g(rng);
    for (int i = 0; i < m_in; ++i) p.b_in[i] += rel * (std::abs(p.b_in[i]) + 0.1) * g(rng);
    seq.push_back(std::move(p));
  }
  return seq;
}

void BM_QpTickSequence(benchmark::State& state) {
  const auto seq = tick_sequence(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                 static_cast<int>(state.range(2)), 256, 1e-3);
  const bool warm = state.range(3) != 0;
  QpSolver solver;
  QpResult result;
  QpWarmStart hint;
  std::size_t k = 0;
  long iterations = 0, active = 0, solves = 0, kept = 0;
  for (auto _ : state) {
    solver.solve(seq[k], result, warm ? &hint : nullptr);
    if (result.status != QpStatus::Optimal) state.SkipWithError(result.message.c_str());
    if (warm) hint.active_in = result.active_set;
    iterations += result.iterations;
    active += result.active_constraints;
    kept += result.warm_started ? 1 : 0;
    ++solves;
    benchmark::DoNotOptimize(result.x.data());
    k = (k + 1) % seq.size();
  }
  const double per = 1.0 / static_cast<double>(std::max(1L, solves));
  state.counters["active_set_changes"] = iterations * per;
  state.counters["active_inequalities"] = active * per;
  state.counters["warm_kept"] = kept * per;  // fraction of warm solves not redone cold
}
BENCHMARK(BM_QpTickSequence)
    ->ArgNames({"n", "m_eq", "m_in", "warm"})
    ->Args({40, 18, 44, 0})
    ->Args({40, 18, 44, 1})
    ->Args({28, 6, 44, 0})
    ->Args({28, 6, 44, 1})
    ->Args({34, 18, 56, 0})
    ->Args({34, 18, 56, 1})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);

void BM_QpGoldfarbIdnani(benchmark::State& state) {
  const auto problems = bench_problems(static_cast<int>(state.range(0)),
                                       static_cast<int>(state.range(1)),
                                       static_cast<int>(state.range(2)));
  QpSolver solver;
  QpResult result;
  std::size_t k = 0;
  long iterations = 0, active = 0, solves = 0;
  for (auto _ : state) {
    solver.solve(problems[k], result);
    if (result.status != QpStatus::Optimal) state.SkipWithError(result.message.c_str());
    iterations += result.iterations;
    active += result.active_constraints;
    ++solves;
    benchmark::DoNotOptimize(result.x.data());
    k = (k + 1) % problems.size();
  }
  state.counters["active_set_changes"] = static_cast<double>(iterations) / std::max(1L, solves);
  state.counters["active_inequalities"] = static_cast<double>(active) / std::max(1L, solves);
}
BENCHMARK(BM_QpGoldfarbIdnani)
    ->Args({34, 18, 56})
    ->Args({34, 18, 0})
    ->Args({34, 0, 0})
    ->Args({12, 6, 40})
    ->Args({40, 28, 60})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(15)
    ->ReportAggregatesOnly(true);

// ALGLIB dense IPM (eps 1e-10), setting up the problem inside the loop as a caller would.
void BM_QpAlglibDenseIpm(benchmark::State& state) {
  const auto problems = bench_problems(static_cast<int>(state.range(0)),
                                       static_cast<int>(state.range(1)),
                                       static_cast<int>(state.range(2)));
  std::size_t k = 0;
  for (auto _ : state) {
    const QpProblem& p = problems[k];
    const int n = static_cast<int>(p.H.rows());
    const int m_eq = static_cast<int>(p.b_eq.size());
    const int m = m_eq + static_cast<int>(p.b_in.size());
    alglib::minqpstate qp;
    alglib::minqpreport report;
    alglib::minqpcreate(n, qp);
    alglib::real_2d_array a, c;
    alglib::real_1d_array b, s, lo, hi, x;
    a.setlength(n, n);
    b.setlength(n);
    s.setlength(n);
    c.setlength(m, n);
    lo.setlength(m);
    hi.setlength(m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) a(i, j) = p.H(i, j);
      b[i] = p.f[i];
      s[i] = 1.0;
    }
    for (int i = 0; i < m; ++i) {
      const bool eq = i < m_eq;
      for (int j = 0; j < n; ++j) c(i, j) = eq ? p.A_eq(i, j) : p.A_in(i - m_eq, j);
      lo[i] = eq ? p.b_eq[i] : p.b_in[i - m_eq];
      hi[i] = eq ? p.b_eq[i] : alglib::fp_posinf;
    }
    alglib::minqpsetquadraticterm(qp, a, true);
    alglib::minqpsetlinearterm(qp, b);
    alglib::minqpsetscale(qp, s);
    alglib::minqpsetlc2dense(qp, c, lo, hi, m);
    alglib::minqpsetalgodenseipm(qp, 1e-10);
    alglib::minqpoptimize(qp);
    alglib::minqpresults(qp, x, report);
    if (report.terminationtype <= 0) state.SkipWithError("ALGLIB failed");
    benchmark::DoNotOptimize(x[0]);
    k = (k + 1) % problems.size();
  }
}
BENCHMARK(BM_QpAlglibDenseIpm)
    ->Args({34, 18, 56})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace phd::ctrl
