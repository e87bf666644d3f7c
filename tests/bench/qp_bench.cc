// Benchmarks of the whole-body controller's QP at its in-use size (n = 34, m_eq = 18,
// m_in = 56): our Goldfarb-Idnani solver (controllers/qp_solver.h) against ALGLIB's dense IPM.
// Each iteration solves the next of 64 random feasible problems (same generator as the tests),
// so the figures are per solve; the median over repetitions is reported.
//
//   phdlab_bench --benchmark_filter=Qp
#include <benchmark/benchmark.h>
#include <optimization.h>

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
