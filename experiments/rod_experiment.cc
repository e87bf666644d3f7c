#include "experiments/rod_experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "experiments/rod_media.h"
#include "experiments/parallel.h"
#include "experiments/resources.h"
#include "physics/errors.h"
#include "physics/single_dof.h"
#include "physics/world.h"

namespace phd::exp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::vector<std::string> kLawTypes{"pd", "phd", "hyperbola", "reid"};

// Ranges of the rod's keys: inside them a run produces an answer (a resonance the chirp can find, a
// finite FRF, loops to measure). The stiffness must be > 0 (k = 0 has no resonance: zeta is null).
constexpr double kMinStiffness_Nm_per_rad = 1e-2, kMaxStiffness_Nm_per_rad = 1e9;  // stiff for dt: diverges, exit 3 (an answer)
constexpr double kMaxDamping_Nms_per_rad = 1e4;
constexpr double kMinTipMass_kg = 1e-3, kMaxTipMass_kg = 100.0;

struct ControllerSpec {
  ctrl::JointImpedance law;
  bool match = false;           // PD: b = "match"
  std::string match_to;         // PD: controller whose FRF PD is synced to
  bool matched_stiffness = false;  // PHD: k = k_PD / (1 - beta), eq. 26
  std::string matched_to;       // PHD: the PD controller giving k_PD
};

double read_beta(Config& c, const std::string& p, double def) {
  if (c.has(p + ".epsilon")) {
    if (c.has(p + ".beta")) c.fail(p + ".beta", "either beta or epsilon, not both");
    const double eps = c.get_double(p + ".epsilon");
    if (!(eps > -1.0 && eps <= 1.0)) c.fail(p + ".epsilon", "a number in (-1, 1]");
    const double beta = ctrl::beta_from_epsilon(eps);
    if (!(beta < 1.0)) c.fail(p + ".epsilon", "a number in (0, 1] (epsilon <= 0 gives beta >= 1: no proactive stiffness)");
    return beta;
  }
  const double beta = c.get_double(p + ".beta", def);
  if (!(beta >= 0.0 && beta < 1.0)) c.fail(p + ".beta", "a number in [0, 1)");
  return beta;
}

ControllerSpec read_controller(Config& c, const std::string& name) {
  const std::string p = "controller." + name;
  if (!c.has(p)) c.fail(p, "a [" + p + "] table for the controller listed in cases.controllers");
  const bool known = std::find(kLawTypes.begin(), kLawTypes.end(), name) != kLawTypes.end();
  const std::string type = c.get_choice(p + ".type", kLawTypes, known ? std::optional<std::string>(name) : std::nullopt);
  ControllerSpec s;
  if (type == "pd") {
    s.law.type = ctrl::ImpedanceType::Pd;
    s.law.pd.k_Nm_per_rad = c.get_double_in(p + ".k", 20.0, kMinStiffness_Nm_per_rad, kMaxStiffness_Nm_per_rad);
    const auto b = c.get_double_or_string(p + ".b", std::string("match"));
    s.match_to = c.get_string(p + ".match_to", std::string("phd"));  // used when b = "match"
    if (std::holds_alternative<std::string>(b)) {
      if (std::get<std::string>(b) != "match") c.fail(p + ".b", "a number >= 0 (N m s/rad) or \"match\"");
      s.match = true;
    } else {
      s.law.pd.b_Nms_per_rad = std::get<double>(b);
      if (!(s.law.pd.b_Nms_per_rad >= 0.0 && s.law.pd.b_Nms_per_rad <= kMaxDamping_Nms_per_rad)) {
        c.fail(p + ".b", "a number in [0, 10000] (N m s/rad) or \"match\"");
      }
    }
  } else if (type == "phd") {
    s.law.type = ctrl::ImpedanceType::Phd;
    const std::string stiffness = c.get_choice(p + ".stiffness", {"k", "matched"}, std::string("k"));
    s.law.phd.beta = read_beta(c, p, 0.3);
    if (stiffness == "matched") {
      s.matched_stiffness = true;
      s.matched_to = c.get_string(p + ".matched_to", std::string("pd"));
    } else {
      s.law.phd.k_Nm_per_rad = c.get_double_in(p + ".k", 20.0, kMinStiffness_Nm_per_rad, kMaxStiffness_Nm_per_rad);
    }
    s.law.phd.n_Nm = c.get_double_in(p + ".n", 0.0, 0.0, 1e4);
    s.law.phd.d_rad_s = c.get_double_in(p + ".d", 1e-3, 0.0, 1e3);
  } else if (type == "hyperbola") {
    s.law.type = ctrl::ImpedanceType::Hyperbola;
    s.law.hyperbola.k_Nm_per_rad = c.get_double_in(p + ".k", 20.0, kMinStiffness_Nm_per_rad, kMaxStiffness_Nm_per_rad);
    s.law.hyperbola.beta = read_beta(c, p, 0.3);
    s.law.hyperbola.lambda_Nm2 = c.get_double_in(p + ".lambda", 0.0, 0.0, 1e4);
  } else {
    s.law.type = ctrl::ImpedanceType::Reid;
    s.law.reid.k_Nm_per_rad = c.get_double_in(p + ".k", 20.0, kMinStiffness_Nm_per_rad, kMaxStiffness_Nm_per_rad);
    s.law.reid.eta = c.get_double(p + ".eta", 0.6 / M_PI);
    if (!(s.law.reid.eta >= 0.0 && s.law.reid.eta * M_PI / 2.0 < 1.0)) c.fail(p + ".eta", "a number in [0, 2/pi)");
  }
  return s;
}

}  // namespace

RodSpec read_rod_spec(Config& c) {
  RodSpec s;
  s.dt_s = c.get_double_in("sim.dt_s", 1e-3, 1e-6, 1e-2);
  s.duration_s = c.get_double_in("sim.duration_s", 60.0, 1e-3, 36000.0);
  s.gravity_mps2 = c.get_double_in("sim.gravity_mps2", 9.81, 0.0, 100.0);
  s.engine = c.get_choice("sim.engine", {"bullet", "rk4"}, std::string("bullet"));

  s.urdf_path = resolve_data_path(c, "robot.urdf", c.get_string("robot.urdf", std::string("assets/rod/rod.urdf")));
  s.tip_link = c.get_string("robot.tip_link", std::string("tip"));
  {
    physics::UrdfLoadOptions probe_options;
    probe_options.load_meshes = false;
    const physics::RobotModel probe = physics::load_urdf(s.urdf_path, probe_options);
    physics::single_dof_dynamics(probe, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.0, 0.0, -s.gravity_mps2));
    const int tip = probe.link_index(s.tip_link);
    if (tip < 0) {
      std::string names;
      for (const auto& l : probe.links) names += (names.empty() ? "" : ", ") + l.name;
      c.fail("robot.tip_link", "a link of " + s.urdf_path + " (it has " + names + ")");
    }
    // Its mass must load the joint: the link hangs below the moving joint, not on the fixed base.
    bool moved = false;
    for (int l = tip; probe.links[l].parent_joint >= 0; l = probe.joints[probe.links[l].parent_joint].parent_link) {
      if (probe.joints[probe.links[l].parent_joint].moves()) moved = true;
    }
    if (!moved) {
      std::string names;
      for (size_t l = 0; l < probe.links.size(); ++l) {
        for (int k = static_cast<int>(l); probe.links[k].parent_joint >= 0;
             k = probe.joints[probe.links[k].parent_joint].parent_link) {
          if (probe.joints[probe.links[k].parent_joint].moves()) {
            names += (names.empty() ? "" : ", ") + probe.links[l].name;
            break;
          }
        }
      }
      c.fail("robot.tip_link", "a link moved by the joint of " + s.urdf_path + " (" + names + "), not one fixed to the base");
    }
  }
  // Distinct: each mass names a case folder.
  const std::vector<double> masses =
      c.get_doubles_in("robot.tip_masses_kg", std::vector<double>{0.66, 4.56}, kMinTipMass_kg, kMaxTipMass_kg, 1, true);

  s.reference = c.get_choice("reference.type", {"constant", "step"}, std::string("constant"));
  s.q_des_rad = c.get_double_in("reference.q_des_rad", 0.0, -M_PI, M_PI);
  // Keys of the variants not chosen are still read (and checked), so that switching a type with --set
  // keeps the file valid; they simply have no effect.
  s.step_rad = c.get_double_in("reference.step_rad", 0.1, -1.0, 1.0);
  s.step_time_s = c.get_double_in("reference.step_time_s", 0.5, 0.0, s.duration_s);

  s.excitation = c.get_choice("excitation.type", {"chirp", "impulse", "none"}, std::string("chirp"));
  {
    s.chirp.f0_hz = c.get_double_in("excitation.f0_hz", 0.05, 1e-4, 0.5 / s.dt_s);
    s.chirp.f1_hz = c.get_double_in("excitation.f1_hz", 5.0, 1e-4, 0.5 / s.dt_s);
    if (!(s.chirp.f1_hz > s.chirp.f0_hz)) c.fail("excitation.f1_hz", "a frequency above excitation.f0_hz");
    // > 0: the FRF divides by the chirp's spectrum.
    s.chirp.amplitude = c.get_double_in("excitation.amplitude_Nm", 0.5, 1e-6, 1e4);
    s.chirp.start_s = c.get_double_in("excitation.start_s", 0.0, 0.0, s.duration_s);
    s.chirp.duration_s =
        c.get_double_in("excitation.duration_s", s.duration_s - s.chirp.start_s, 1e-3, s.duration_s - s.chirp.start_s);
  }
  {
    s.pulse.impulse = c.get_double_in("excitation.impulse_Nms", 0.05, -100.0, 100.0);
    if (s.excitation == "impulse" && s.pulse.impulse == 0.0) {
      c.fail("excitation.impulse_Nms", "a non-zero impulse (N m s): the response metrics measure what it causes");
    }
    s.pulse.start_s = c.get_double_in("excitation.time_s", 0.5, 0.0, s.duration_s);
    s.pulse.width_s = c.get_double_in("excitation.width_s", 0.01, s.dt_s, s.duration_s);
  }

  s.gravity_compensation = c.get_bool("gravity_compensation.enabled", true);
  s.gcomp_mass_error = c.get_double_in("gravity_compensation.mass_error", 0.0, -1.0, 10.0);

  s.q_sensor.noise_std = c.get_double_in("sensor.q_noise_rad", 0.0, 0.0, 1.0);
  s.q_sensor.quantum = c.get_double_in("sensor.q_quantum_rad", 0.0, 0.0, 1.0);
  s.qd_sensor.noise_std = c.get_double_in("sensor.qd_noise_rad_s", 0.0, 0.0, 100.0);
  s.filter_velocity = c.get_bool("filter.velocity", false);
  s.filter_torque = c.get_bool("filter.torque", false);
  {
    s.filter.cutoff_rad_s = c.get_double_in("filter.cutoff_rad_s", 120.0, 1e-3, M_PI / s.dt_s * 0.999);
    s.filter.damping = c.get_double_in("filter.damping", 0.7071067811865476, 1e-3, 10.0);
  }
  s.torque_limit_Nm = c.get_double_in("actuator.torque_limit_Nm", 0.0, 0.0, 1e6);

  {
    const std::vector<double> band = c.get_doubles_in("analysis.fit_band_hz", std::vector<double>{0.1, 4.0}, 1e-4, 0.5 / s.dt_s);
    if (band.size() != 2 || !(band[1] > band[0])) {
      c.fail("analysis.fit_band_hz", "[f_lo, f_hi] with 0 < f_lo < f_hi (Hz)");
    }
    s.fit_f_lo_hz = band[0];
    s.fit_f_hi_hz = band[1];
    // The FRF resolution is 1 / duration: the eq. 13 fit needs a handful of bins inside its band.
    const double bins = (std::min(band[1], s.chirp.f1_hz) - std::max(band[0], s.chirp.f0_hz)) * s.duration_s;
    if (s.excitation == "chirp" && bins < 8.0) {
      char why[200];
      std::snprintf(why, sizeof why,
                    "at least 8 FRF bins in the band (a %g s record resolves %g Hz: %.1f bins; widen the band or "
                    "lengthen sim.duration_s)",
                    s.duration_s, 1.0 / s.duration_s, bins);
      c.fail("analysis.fit_band_hz", why);
    }
    s.loop_band = c.get_double_in("analysis.loop_band", 0.15, 0.01, 0.9);
    // The loops are the chirp's cycles: a frequency outside the sweep has none near it.
    s.loop_frequencies_hz = s.excitation == "chirp"
        ? c.get_doubles_in("analysis.loop_frequencies_hz", s.loop_frequencies_hz, s.chirp.f0_hz, s.chirp.f1_hz, 0)
        : c.get_doubles_in("analysis.loop_frequencies_hz", s.loop_frequencies_hz, 1e-4, 0.5 / s.dt_s, 0);
  }
  s.write_timeseries = c.get_bool("output.timeseries", true);
  s.decimate = static_cast<int>(c.get_int_in("output.decimate", 1, 1, 1000000));

  // Controllers and cases.
  std::vector<std::string> names = c.get_strings("cases.controllers", c.table_keys("controller"));
  if (names.empty()) c.fail("cases.controllers", "at least one controller");
  // Every controller table is read and checked; the cases use the listed ones.
  std::map<std::string, ControllerSpec> specs;
  for (const std::string& n : c.table_keys("controller")) {
    c.check_name("controller." + n, n);  // it names the case folders
    specs[n] = read_controller(c, n);
  }
  for (size_t i = 0; i < names.size(); ++i) {
    if (!specs.count(names[i])) specs[names[i]] = read_controller(c, names[i]);  // fails: no such table
    for (size_t j = 0; j < i; ++j) {
      if (names[i] == names[j]) c.fail("cases.controllers", "distinct names ('" + names[i] + "' twice)");
    }
  }
  for (auto& [n, sp] : specs) {
    if (std::find(names.begin(), names.end(), n) == names.end()) continue;
    if (sp.matched_stiffness) {
      auto it = specs.find(sp.matched_to);
      if (it == specs.end() || it->second.law.type != ctrl::ImpedanceType::Pd) {
        c.fail("controller." + n + ".matched_to", "the name of a PD controller of this file");
      }
      sp.law.phd.k_Nm_per_rad = ctrl::matched_phd_stiffness(it->second.law.pd.k_Nm_per_rad, sp.law.phd.beta);
    }
    if (sp.match) {
      if (s.excitation != "chirp") c.fail("controller." + n + ".b", "a number: \"match\" needs excitation.type = \"chirp\"");
      auto it = specs.find(sp.match_to);
      const bool listed = std::find(names.begin(), names.end(), sp.match_to) != names.end();
      if (it == specs.end() || it->second.match || !listed) {
        c.fail("controller." + n + ".match_to", "a controller listed in cases.controllers with a fixed law");
      }
    }
  }
  check_case_count(c, "robot.tip_masses_kg", names.size(), "cases.controllers", masses.size(), "robot.tip_masses_kg");
  for (const std::string& n : names) {
    for (double m : masses) {
      RodCase rc;
      rc.controller = n;
      rc.name = n + "_m" + exact_label(m) + "kg";
      rc.law = specs[n].law;
      rc.tip_mass_kg = m;
      rc.match_pd_damping = specs[n].match;
      rc.match_to = specs[n].match_to;
      s.cases.push_back(rc);
    }
  }
  return s;
}

std::shared_ptr<const physics::RobotModel> load_rod_model(const RodSpec& spec, double tip_mass_kg, bool load_meshes) {
  physics::UrdfLoadOptions opt;
  opt.link_mass_kg[spec.tip_link] = tip_mass_kg;
  opt.load_meshes = load_meshes;
  return std::make_shared<const physics::RobotModel>(physics::load_urdf(spec.urdf_path, opt));
}

std::int64_t rod_steps(const RodSpec& spec) { return std::llround(spec.duration_s / spec.dt_s); }

double rod_sample_time(const RodSpec& spec, std::int64_t i) {
  const double rate_hz = std::round(1.0 / spec.dt_s);
  const bool whole_rate = std::abs(rate_hz * spec.dt_s - 1.0) < 1e-12;
  return whole_rate ? static_cast<double>(i) / rate_hz : static_cast<double>(i) * spec.dt_s;
}

std::size_t RodMediaTrace::frame_at(double t_s, double dt_s) const {
  if (steps <= 0 || frame_ticks.empty()) return 0;
  const std::int64_t k = std::clamp<std::int64_t>(std::llround(t_s / dt_s), 0, steps - 1);
  const auto it = std::lower_bound(frame_ticks.begin(), frame_ticks.end(), k);
  return static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - frame_ticks.begin(), frame_ticks.size() - 1));
}

namespace {

// A figure series of n samples, fed one at a time: every sample while n <= kFigurePoints, else per bin
// of ceil(n / (kFigurePoints / 4)) samples the first, the lowest, the highest (first of equals) and the
// last, in sample order, each once.
class FigureSeries {
 public:
  FigureSeries(std::int64_t n, std::vector<double>& x, std::vector<double>& y) : x_(x), y_(y) {
    constexpr std::int64_t bins = RodMediaTrace::kFigurePoints / 4;
    bin_ = n <= RodMediaTrace::kFigurePoints ? 1 : (n + bins - 1) / bins;
    x_.reserve(static_cast<std::size_t>(std::min(n, RodMediaTrace::kFigurePoints)));
    y_.reserve(x_.capacity());
  }
  void add(double x, double y) {
    if (bin_ == 1) {
      x_.push_back(x);
      y_.push_back(y);
      return;
    }
    if (count_ == 0) {
      first_ = lo_ = hi_ = {x, y, 0};
    } else {
      if (y < lo_.y) lo_ = {x, y, count_};
      if (y > hi_.y) hi_ = {x, y, count_};
    }
    last_ = {x, y, count_};
    if (++count_ == bin_) finish();
  }
  void finish() {
    if (count_ == 0) return;
    emit(first_);
    const Point& a = lo_.k < hi_.k ? lo_ : hi_;
    const Point& b = lo_.k < hi_.k ? hi_ : lo_;
    if (a.k != first_.k) emit(a);
    if (b.k != a.k && b.k != last_.k) emit(b);
    if (last_.k != first_.k && last_.k != a.k) emit(last_);
    count_ = 0;
  }

 private:
  struct Point {
    double x = 0.0, y = 0.0;
    std::int64_t k = 0;  // index in the bin
  };
  void emit(const Point& p) {
    x_.push_back(p.x);
    y_.push_back(p.y);
  }
  std::vector<double>& x_;
  std::vector<double>& y_;
  std::int64_t bin_ = 1, count_ = 0;
  Point first_, lo_, hi_, last_;
};

}  // namespace

RodSignals simulate_rod_case(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
                             std::uint64_t seed, const RodRecording& rec, RodCaseResult& r) {
  const Eigen::Vector3d g(0.0, 0.0, -spec.gravity_mps2);
  const physics::SingleDofDynamics truth = physics::single_dof_dynamics(*model, Eigen::Isometry3d::Identity(), g);
  const physics::SingleDofDynamics predicted = physics::single_dof_dynamics(
      *model, Eigen::Isometry3d::Identity(), g, {{spec.tip_link, 1.0 + spec.gcomp_mass_error}});
  const std::int64_t n = rod_steps(spec);

  const bool step_reference = spec.reference == "step";
  const bool chirp = spec.excitation == "chirp", impulse = spec.excitation == "impulse";
  r.inertia_kgm2 = truth.inertia_kgm2;
  r.steps = n;
  r.media.steps = n;
  RodSignals sig;
  if (chirp) {
    sig.dq_rad.resize(static_cast<std::size_t>(n));
    sig.tau_controller_Nm.resize(static_cast<std::size_t>(n));
  }
  if (step_reference || impulse) sig.q_rad.resize(static_cast<std::size_t>(n));
  std::optional<FigureSeries> fig_q, fig_tau, fig_chirp;
  if (rec.figure) {
    fig_q.emplace(n, r.media.q_t_s, r.media.q_rad);
    fig_tau.emplace(n, r.media.tau_t_s, r.media.tau_controller_Nm);
    if (rec.chirp_figure) fig_chirp.emplace(n, r.media.chirp_t_s, r.media.tau_chirp_Nm);
  }
  r.media.frame_ticks = rec.frame_ticks;
  r.media.frame_q_rad.reserve(rec.frame_ticks.size());
  r.media.frame_tau_chirp_Nm.reserve(rec.frame_ticks.size());
  std::size_t next_frame = 0;
  const std::int64_t decimate = spec.decimate;

  ctrl::SensorModel q_sensor(spec.q_sensor, seed * 2 + 0), qd_sensor(spec.qd_sensor, seed * 2 + 1);
  ctrl::SecondOrderLowPass vel_filter, tau_filter;
  if (spec.filter_velocity) vel_filter = ctrl::SecondOrderLowPass(spec.filter, spec.dt_s);
  if (spec.filter_torque) tau_filter = ctrl::SecondOrderLowPass(spec.filter, spec.dt_s);

  // Plant: Bullet, or the RK4 reference over the same equation of motion.
  std::unique_ptr<physics::World> world;
  std::unique_ptr<physics::Rk4SingleDof> rk4;
  Eigen::VectorXd qv(1), qdv(1), tauv(1);
  if (spec.engine == "bullet") {
    physics::WorldOptions wo;
    wo.dt_s = spec.dt_s;
    wo.gravity_mps2 = g;
    world = std::make_unique<physics::World>(wo);
    physics::BodyOptions bo;
    bo.fixed_base = true;
    bo.collisions = false;  // nothing to touch: the rig stands alone
    world->add_body(model, bo);
    qv[0] = spec.q_des_rad;
    qdv[0] = 0.0;
    world->set_joint_state(0, qv, qdv);
  } else {
    rk4 = std::make_unique<physics::Rk4SingleDof>(truth);
    rk4->q_rad = spec.q_des_rad;
  }

  for (std::int64_t i = 0; i < n; ++i) {
    const double t = rod_sample_time(spec, i);
    double q, qd;
    if (world) {
      world->joint_positions(0, qv);
      world->joint_velocities(0, qdv);
      q = qv[0];
      qd = qdv[0];
    } else {
      q = rk4->q_rad;
      qd = rk4->qd_rad_s;
    }
    if (!std::isfinite(q) || !std::isfinite(qd) || std::abs(qd) > 1e3) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "case '%s': simulation diverged at t = %.3f s, joint '%s': q = %g rad, qd = %g rad/s",
                    c.name.c_str(), t, model->joints[model->dof_joints[0]].name.c_str(), q, qd);
      throw SimulationError(buf);
    }
    double q_meas = q_sensor.measure(q);
    double qd_meas = qd_sensor.measure(qd);
    if (spec.filter_velocity) qd_meas = vel_filter.step(qd_meas);
    const double q_des = step_reference && t >= spec.step_time_s ? spec.q_des_rad + spec.step_rad : spec.q_des_rad;
    const double dq = q_des - q_meas, dqd = -qd_meas;
    const ctrl::ImpedanceTorque law = c.law.torque(dq, dqd);
    double tau_ctrl = law.total_Nm();
    if (spec.filter_torque) tau_ctrl = tau_filter.step(tau_ctrl);
    const double tau_gcomp = spec.gravity_compensation ? -predicted.gravity_torque_Nm(q_meas) : 0.0;
    const double tau_ext = chirp ? spec.chirp.value(t) : impulse ? spec.pulse.value(t) : 0.0;
    double tau = tau_ctrl + tau_gcomp + tau_ext;
    if (spec.torque_limit_Nm > 0.0) tau = std::clamp(tau, -spec.torque_limit_Nm, spec.torque_limit_Nm);

    // Recording: timeseries.csv rows as they are produced, the analysis signals, the summary maxima,
    // the figure series and the frame states.
    if (rec.timeseries != nullptr && i % decimate == 0) {
      rec.timeseries->row({t, q, qd, q_meas, qd_meas, q_des, dq, dqd, law.spring_Nm, law.damping_Nm, tau_ctrl, tau_gcomp,
                           truth.gravity_torque_Nm(q), tau_ext, tau});
    }
    if (chirp) {
      sig.dq_rad[i] = dq;
      sig.tau_controller_Nm[i] = tau_ctrl;
    }
    if (!sig.q_rad.empty()) sig.q_rad[i] = q;
    r.max_abs_displacement_rad = std::max(r.max_abs_displacement_rad, std::abs(q - spec.q_des_rad));
    r.max_abs_torque_Nm = std::max(r.max_abs_torque_Nm, std::abs(tau));
    if (fig_q) {
      fig_q->add(t, q);
      fig_tau->add(t, tau_ctrl);
      if (fig_chirp) fig_chirp->add(t, tau_ext);
    }
    while (next_frame < rec.frame_ticks.size() && rec.frame_ticks[next_frame] == i) {
      r.media.frame_q_rad.push_back(q);
      r.media.frame_tau_chirp_Nm.push_back(tau_ext);
      ++next_frame;
    }

    if (world) {
      tauv[0] = tau;
      world->set_joint_torques(0, tauv);
      world->step();
    } else {
      rk4->step(spec.dt_s, tau);
    }
    if ((i & 4095) == 0) throw_if_interrupted();
  }
  if (fig_q) {
    fig_q->finish();
    fig_tau->finish();
    if (fig_chirp) fig_chirp->finish();
  }
  return sig;
}

namespace {

nlohmann::json law_json(const ctrl::JointImpedance& law) {
  nlohmann::json j;
  j["type"] = ctrl::to_string(law.type);
  switch (law.type) {
    case ctrl::ImpedanceType::Pd:
      j["k_Nm_per_rad"] = law.pd.k_Nm_per_rad;
      j["b_Nms_per_rad"] = law.pd.b_Nms_per_rad;
      break;
    case ctrl::ImpedanceType::Phd:
      j["k_Nm_per_rad"] = law.phd.k_Nm_per_rad;
      j["beta"] = law.phd.beta;
      j["n_Nm"] = law.phd.n_Nm;
      j["d_rad_s"] = law.phd.d_rad_s;
      break;
    case ctrl::ImpedanceType::Hyperbola:
      j["k_Nm_per_rad"] = law.hyperbola.k_Nm_per_rad;
      j["beta"] = law.hyperbola.beta;
      j["lambda_Nm2"] = law.hyperbola.lambda_Nm2;
      break;
    case ctrl::ImpedanceType::Reid:
      j["k_Nm_per_rad"] = law.reid.k_Nm_per_rad;
      j["eta"] = law.reid.eta;
      break;
  }
  return j;
}

double json_number(double v) { return std::isfinite(v) ? v : 0.0; }

const std::vector<std::string> kTimeseriesColumns{
    "t_s",           "q_rad",          "qd_rad_s",          "q_meas_rad",   "qd_meas_rad_s",
    "q_des_rad",     "dq_rad",         "dqd_rad_s",         "tau_spring_Nm", "tau_damping_Nm",
    "tau_controller_Nm", "tau_gcomp_Nm", "tau_gravity_Nm", "tau_chirp_Nm", "tau_applied_Nm"};

void write_frf_files(const RodCase& c, const RodCaseResult& r, OutputDir& out) {
  if (!r.frf) return;
  std::vector<double> f, mag, mag_db, phase, fit_mag, fit_phase;
  for (size_t i = 0; i < r.frf->f_hz.size(); ++i) {
    f.push_back(r.frf->f_hz[i]);
    mag.push_back(std::abs(r.frf->h[i]));
    mag_db.push_back(20.0 * std::log10(mag.back()));
    phase.push_back(std::arg(r.frf->h[i]) * 180.0 / M_PI);
    const std::complex<double> m = r.fit->model(f.back());
    fit_mag.push_back(std::abs(m));
    fit_phase.push_back(std::arg(m) * 180.0 / M_PI);
  }
  CsvTable csv;
  csv.add("f_hz", f);
  csv.add("mag_rad_per_Nm", mag);
  csv.add("mag_db", mag_db);
  csv.add("phase_deg", phase);
  csv.add("fit_mag_rad_per_Nm", fit_mag);
  csv.add("fit_phase_deg", fit_phase);
  out.write_text(c.name + "/frf.csv", csv.to_string());

  std::vector<double> cf, ce, ca, cz;
  for (const LoopCycle& cy : r.cycles) {
    cf.push_back(cy.f_hz);
    ce.push_back(cy.energy_J);
    ca.push_back(cy.amplitude_rad);
    cz.push_back(cy.zeta);
  }
  CsvTable cyc;
  cyc.add("f_hz", cf);
  cyc.add("energy_J", ce);
  cyc.add("amplitude_rad", ca);
  cyc.add("zeta", cz);
  out.write_text(c.name + "/cycles.csv", cyc.to_string());
}

// The single loop nearest each requested frequency (and the resonance), for Fig. 6 d-f: fills r.loops
// and r.loops_json from the case's signals; writes loops.csv.
void select_loops(const RodSpec& spec, const RodSignals& sig, double f_res, RodCaseResult& r, OutputDir* out,
                  const RodCase& c) {
  if (r.cycles.empty()) return;
  std::vector<std::pair<std::string, double>> wanted;
  for (double f : spec.loop_frequencies_hz) wanted.emplace_back(f < f_res ? "low" : "high", f);
  wanted.emplace_back("resonance", f_res);
  std::sort(wanted.begin(), wanted.end(), [](auto& a, auto& b) { return a.second < b.second; });
  std::vector<double> band_index, band_f, t, dq, tau;
  for (size_t w = 0; w < wanted.size(); ++w) {
    const auto& [label, f] = wanted[w];
    const LoopCycle* best = &r.cycles.front();
    for (const LoopCycle& cy : r.cycles) {
      if (std::abs(std::log(cy.f_hz / f)) < std::abs(std::log(best->f_hz / f))) best = &cy;
    }
    RodLoop loop;
    loop.band = label;
    loop.wanted_hz = f;
    loop.cycle = *best;
    double mean_tau = 0.0;
    for (std::int64_t i = best->begin; i < best->end; ++i) {
      mean_tau += sig.tau_controller_Nm[i];
      loop.t_s.push_back(rod_sample_time(spec, i));
      loop.dq_rad.push_back(sig.dq_rad[i]);
      loop.tau_controller_Nm.push_back(sig.tau_controller_Nm[i]);
    }
    mean_tau /= static_cast<double>(std::max<std::int64_t>(1, best->end - best->begin));
    // zeta per loop: ~0 for a near-linear loop, beta/pi for a hysteretic one; mean torque: the bias.
    r.loops_json.push_back({{"band", label}, {"index", w}, {"f_hz", best->f_hz}, {"energy_J", best->energy_J},
                            {"amplitude_rad", best->amplitude_rad}, {"zeta", best->zeta}, {"mean_torque_Nm", mean_tau}});
    band_index.insert(band_index.end(), loop.t_s.size(), static_cast<double>(w));
    band_f.insert(band_f.end(), loop.t_s.size(), best->f_hz);
    t.insert(t.end(), loop.t_s.begin(), loop.t_s.end());
    dq.insert(dq.end(), loop.dq_rad.begin(), loop.dq_rad.end());
    tau.insert(tau.end(), loop.tau_controller_Nm.begin(), loop.tau_controller_Nm.end());
    r.loops.push_back(std::move(loop));
  }
  CsvTable csv;  // band: index into summary "loops" (sorted by frequency: low, resonance, high)
  csv.add("band", band_index);
  csv.add("f_hz", band_f);
  csv.add("t_s", t);
  csv.add("dq_rad", dq);
  csv.add("tau_controller_Nm", tau);
  if (out) out->write_text(c.name + "/loops.csv", csv.to_string());
}

// The analysis of one case right after its simulation, while its signals are alive: FRF, eq. 13 fit,
// cycles, eq. 14 zeta, the single loops; step or impulse metrics.
void analyse_case(const RodSpec& spec, const RodCase& c, RodSignals& sig, RodCaseResult& r, OutputDir* out) {
  if (spec.excitation == "chirp") {
    const Chirp& chirp = spec.chirp;
    // The FRF of the displacement q_meas - q_des = -dq (an exact negation in IEEE arithmetic, so dq's
    // storage serves both) over the chirp torque (recomputed: a function of t alone).
    std::vector<double> tau_chirp(sig.dq_rad.size());
    for (size_t k = 0; k < tau_chirp.size(); ++k) tau_chirp[k] = chirp.value(rod_sample_time(spec, static_cast<std::int64_t>(k)));
    for (double& v : sig.dq_rad) v = -v;
    r.frf = compute_frf(tau_chirp, sig.dq_rad, spec.dt_s, chirp.f0_hz, chirp.f1_hz);
    for (double& v : sig.dq_rad) v = -v;
    std::vector<double>().swap(tau_chirp);
    r.fit = fit_complex_stiffness(*r.frf, spec.fit_f_lo_hz, spec.fit_f_hi_hz);
    r.cycles = chirp_cycles(chirp, spec.dt_s, sig.dq_rad, sig.tau_controller_Nm, c.law.stiffness_Nm_per_rad());
    // Eq. 14 on the loops the rod really made near its natural frequency (its own cycles, not the
    // chirp's: a lightly damped rod keeps ringing at f_n while the sweep moves on).
    double peak = 0.0;
    for (double v : sig.dq_rad) peak = std::max(peak, std::abs(v));
    const std::vector<LoopCycle> own = response_cycles(spec.dt_s, sig.dq_rad, sig.tau_controller_Nm,
                                                       c.law.stiffness_Nm_per_rad(), 0.05 * peak);
    r.zeta_loop = loop_zeta(own, r.fit->natural_frequency_hz(), spec.loop_band, 0.5, &r.loop_cycles_used);
    select_loops(spec, sig, r.fit->natural_frequency_hz(), r, out, c);
  }
  if (spec.reference == "step") {
    r.step = step_metrics(sig.q_rad, spec.dt_s, spec.step_time_s, spec.q_des_rad, spec.q_des_rad + spec.step_rad);
  }
  if (spec.excitation == "impulse") {
    r.impulse = impulse_metrics(sig.q_rad, spec.dt_s, spec.pulse.start_s, spec.q_des_rad);
  }
}

// The ticks frames show: the snapshot's and every video frame's (k / fps), clamped to the run.
std::vector<std::int64_t> frame_ticks(const RodSpec& spec, const MediaSpec& media, const RunContext& ctx) {
  std::vector<std::int64_t> ticks;
  const std::int64_t n = rod_steps(spec);
  if (n <= 0) return ticks;
  auto add = [&](double t_s) { ticks.push_back(std::clamp<std::int64_t>(std::llround(t_s / spec.dt_s), 0, n - 1)); };
  if (ctx.options.snapshot_time_s) add(*ctx.options.snapshot_time_s);
  if (ctx.out && ctx.options.video) {
    const std::int64_t frames = static_cast<std::int64_t>(std::floor(spec.duration_s * media.video.fps + 1e-9));
    for (std::int64_t k = 0; k < frames; ++k) add(static_cast<double>(k) / media.video.fps);
  }
  std::sort(ticks.begin(), ticks.end());
  ticks.erase(std::unique(ticks.begin(), ticks.end()), ticks.end());
  return ticks;
}

}  // namespace

std::uint64_t rod_memory_bytes(const RodSpec& spec, int running, bool figures, std::int64_t frames) {
  const std::uint64_t n = static_cast<std::uint64_t>(std::max<std::int64_t>(0, rod_steps(spec)));
  // Per running case, bytes per sample: chirp runs keep dq and tau_controller and, while the FRF is
  // computed, the chirp torque, a copy of each record and the two transforms (40); step and impulse
  // runs keep q.
  std::uint64_t per_sample = 0;
  if (spec.excitation == "chirp") per_sample += 16 + 40;
  if (spec.reference == "step" || spec.excitation == "impulse") per_sample += 8;
  // Per case kept: FRF bins (f and complex h), chirp cycles, figure series, frame states.
  const double band_hz = spec.excitation == "chirp" ? spec.chirp.f1_hz - spec.chirp.f0_hz : 0.0;
  const std::uint64_t bins = static_cast<std::uint64_t>(band_hz * spec.duration_s) + 1;
  const std::uint64_t cycles = static_cast<std::uint64_t>(spec.chirp.f1_hz * spec.duration_s) + 1;
  const std::uint64_t figure_points =
      std::min<std::uint64_t>(n, static_cast<std::uint64_t>(RodMediaTrace::kFigurePoints));
  std::uint64_t kept = bins * 48 + (spec.excitation == "chirp" ? cycles * sizeof(LoopCycle) : 0) +
                       static_cast<std::uint64_t>(frames) * 24 + (figures ? figure_points * 48 : 0);
  constexpr std::uint64_t kBase = 64ull << 20;  // the process, models, FFTW plans, renderer
  const std::uint64_t cases = spec.cases.size();
  return kBase + static_cast<std::uint64_t>(running) * n * per_sample + cases * kept;
}

void run_rod_experiment(RunContext& ctx) {
  RodSpec spec = read_rod_spec(ctx.config);
  const MediaSpec media = read_media_spec(ctx.config);
  ctx.config.check_unknown_keys();

  // Fixed laws first; PD "match" cases then take b from their target's FRF at the first tip mass.
  // Cases are independent (own World, own seed, own result slot), so they may run on several threads.
  std::vector<size_t> fixed, matched;
  for (size_t i = 0; i < spec.cases.size(); ++i) (spec.cases[i].match_pd_damping ? matched : fixed).push_back(i);

  // Refuse up front what cannot fit: the FRF's transform length is an int, and the machine's memory.
  const std::int64_t steps = rod_steps(spec);
  if (spec.excitation == "chirp" && steps > std::numeric_limits<int>::max()) {
    ctx.config.fail("sim.duration_s", "at most 2^31 - 1 samples for the FRF (sim.duration_s / sim.dt_s = " +
                                          std::to_string(steps) + ")");
  }
  const bool figures = ctx.out && ctx.options.figures;
  RodRecording rec;
  rec.frame_ticks = frame_ticks(spec, media, ctx);
  const int running = std::max(worker_count(ctx.options.jobs, fixed.size()), worker_count(ctx.options.jobs, matched.size()));
  check_memory(ctx.config.source(), rod_memory_bytes(spec, running, figures, static_cast<std::int64_t>(rec.frame_ticks.size())),
               available_memory_bytes(), spec.cases.size(), spec.duration_s,
               "shorten sim.duration_s, lower --jobs or run fewer cases");

  // The simulation models need no meshes; the video and snapshot draw them (read now, so that a mesh
  // that cannot be read is refused before anything runs).
  std::map<double, std::shared_ptr<const physics::RobotModel>> models, drawn;
  std::vector<std::shared_ptr<const physics::RobotModel>> drawn_models;
  const bool draws_scene = (ctx.out && ctx.options.video) || ctx.options.snapshot_time_s.has_value();
  for (const RodCase& c : spec.cases) {
    if (!models.count(c.tip_mass_kg)) models[c.tip_mass_kg] = load_rod_model(spec, c.tip_mass_kg);
    if (draws_scene && !drawn.count(c.tip_mass_kg)) drawn[c.tip_mass_kg] = load_rod_model(spec, c.tip_mass_kg, true);
    if (draws_scene) drawn_models.push_back(drawn[c.tip_mass_kg]);
  }
  const double first_mass = spec.cases.front().tip_mass_kg;
  ctx.input_checked();

  std::vector<RodCaseResult> results(spec.cases.size());
  std::atomic<size_t> done{0};
  auto simulate = [&](size_t i) {
    RodCase& c = spec.cases[i];
    ctx.progress.update(static_cast<double>(done++) / spec.cases.size(), "case " + c.name);
    RodCaseResult& r = results[i];
    RodRecording case_rec;
    case_rec.figure = figures;
    case_rec.chirp_figure = figures && i == 0 && spec.excitation != "none";
    case_rec.frame_ticks = rec.frame_ticks;
    std::unique_ptr<CsvStream> csv;
    if (ctx.out && spec.write_timeseries) csv = open_csv_stream(*ctx.out, c.name + "/timeseries.csv", kTimeseriesColumns);
    case_rec.timeseries = csv.get();
    RodSignals sig = simulate_rod_case(spec, c, models[c.tip_mass_kg], ctx.seed * 1000 + i, case_rec, r);
    if (csv) csv->close();
    analyse_case(spec, c, sig, r, ctx.out);
    if (ctx.out) write_frf_files(c, r, *ctx.out);
  };
  parallel_for(fixed, ctx.options.jobs, simulate);
  for (size_t i : matched) {
    RodCase& c = spec.cases[i];
    size_t target = spec.cases.size();
    for (size_t j = 0; j < spec.cases.size(); ++j) {
      if (spec.cases[j].controller == c.match_to && spec.cases[j].tip_mass_kg == first_mass) target = j;
    }
    if (target == spec.cases.size() || !results[target].frf) throw std::logic_error("PD match target missing");
    const double J1 = results[target].inertia_kgm2;
    c.law.pd.b_Nms_per_rad =
        match_pd_damping(*results[target].frf, c.law.pd.k_Nm_per_rad, J1, spec.fit_f_lo_hz, spec.fit_f_hi_hz);
  }
  parallel_for(matched, ctx.options.jobs, simulate);
  ctx.progress.update(1.0, "analysis and outputs");

  nlohmann::json cases = nlohmann::json::array();
  for (size_t i = 0; i < spec.cases.size(); ++i) {
    const RodCase& c = spec.cases[i];
    const RodCaseResult& r = results[i];
    nlohmann::json j;
    j["name"] = c.name;
    j["controller"] = c.controller;
    j["controller_type"] = ctrl::to_string(c.law.type);
    j["law"] = law_json(c.law);
    if (c.match_pd_damping) j["law"]["b_matched_to"] = c.match_to;
    j["tip_mass_kg"] = c.tip_mass_kg;
    j["inertia_kgm2"] = r.inertia_kgm2;
    j["nominal_zeta"] = c.law.nominal_zeta(r.inertia_kgm2);
    j["model_natural_frequency_hz"] = std::sqrt(c.law.stiffness_Nm_per_rad() / r.inertia_kgm2) / (2.0 * M_PI);
    j["max_abs_displacement_rad"] = r.max_abs_displacement_rad;
    j["max_abs_torque_Nm"] = r.max_abs_torque_Nm;
    if (r.fit) {
      const ComplexStiffnessFit& f = *r.fit;
      j["zeta_frf"] = f.zeta();
      j["zeta_loop"] = json_number(r.zeta_loop);
      j["loop_cycles_used"] = r.loop_cycles_used;
      j["fit"] = {{"k", f.k},
                  {"J", f.J},
                  {"b", f.b},
                  {"h", f.h},
                  {"units", "k, h: N m/rad; J: kg m^2; b: N m s/rad"},
                  {"zeta_msd", f.zeta_msd()},
                  {"zeta_hysteretic", f.zeta_hysteretic()},
                  {"natural_frequency_hz", f.natural_frequency_hz()},
                  {"rms_log_error", f.rms_log_error},
                  {"bins", f.bins},
                  {"band_hz", {spec.fit_f_lo_hz, spec.fit_f_hi_hz}}};
      j["frf"] = {{"band_hz", {r.frf->f_lo_hz, r.frf->f_hi_hz}},
                  {"resolution_hz", r.frf->resolution_hz},
                  {"bins", r.frf->f_hz.size()}};
      j["loops"] = r.loops_json;
    }
    if (r.step) {
      const StepMetrics& m = *r.step;
      j["step"] = {{"overshoot_pct", m.overshoot_pct},
                   {"rise_time_s", json_number(m.rise_time_s)},
                   {"settling_time_s", json_number(m.settling_time_s)},
                   {"peak_time_s", m.peak_time_s},
                   {"final_error_rad", m.final_error}};
    }
    if (r.impulse) {
      const ImpulseMetrics& m = *r.impulse;
      j["impulse"] = {{"peak_rad", m.peak},
                      {"peak_time_s", m.peak_time_s},
                      {"overshoot", m.overshoot},
                      {"settling_time_s", m.settling_time_s}};
    }
    cases.push_back(j);
  }
  ctx.summary["cases"] = cases;

  // Inertia sensitivity per controller: zeta at the last tip mass over zeta at the first.
  if (spec.excitation == "chirp") {
    nlohmann::json cmp = nlohmann::json::object();
    for (size_t i = 0; i < spec.cases.size(); ++i) {
      for (size_t j = i + 1; j < spec.cases.size(); ++j) {
        const RodCase &a = spec.cases[i], &b = spec.cases[j];
        if (a.controller != b.controller || a.tip_mass_kg != first_mass) continue;
        const double J1 = results[i].inertia_kgm2, J2 = results[j].inertia_kgm2;
        cmp[a.controller] = {{"tip_masses_kg", {a.tip_mass_kg, b.tip_mass_kg}},
                             {"zeta_frf_ratio", results[j].fit->zeta() / results[i].fit->zeta()},
                             {"zeta_loop_ratio", json_number(results[j].zeta_loop / results[i].zeta_loop)},
                             {"sqrt_J1_over_J2", std::sqrt(J1 / J2)}};
      }
    }
    ctx.summary["inertia_sensitivity"] = cmp;
  }
  write_rod_media(ctx, spec, media, results, drawn_models);
}

}  // namespace phd::exp
