#include "experiments/rod_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "experiments/output.h"
#include "physics/errors.h"

namespace phd::exp {

std::array<double, 15> RodSample::values() const {
  return {t_s,           q_rad,          qd_rad_s,          q_meas_rad,   qd_meas_rad_s,
          q_des_rad,     dq_rad,         dqd_rad_s,         tau_spring_Nm, tau_damping_Nm,
          tau_controller_Nm, tau_gcomp_Nm, tau_gravity_Nm, tau_ext_Nm,   tau_applied_Nm};
}

const std::vector<std::string>& rod_sample_channels() {
  static const std::vector<std::string> names{
      "t_s",           "q_rad",          "qd_rad_s",          "q_meas_rad",   "qd_meas_rad_s",
      "q_des_rad",     "dq_rad",         "dqd_rad_s",         "tau_spring_Nm", "tau_damping_Nm",
      "tau_controller_Nm", "tau_gcomp_Nm", "tau_gravity_Nm", "tau_chirp_Nm", "tau_applied_Nm"};
  return names;
}

RodCaseSim::RodCaseSim(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
                       std::uint64_t seed)
    : spec_(spec), case_(c), model_(std::move(model)), seed_(seed), steps_(rod_steps(spec)) {
  spec_.cases.clear();  // a case needs only its own
  reset();
}

void RodCaseSim::reset() {
  tick_ = 0;
  sample_ = RodSample{};
  start_signal_chain();
  build_plant(spec_.q_des_rad, 0.0);
}

// Sensor models seeded per case; filters when switched on.
void RodCaseSim::start_signal_chain() {
  q_sensor_.emplace(spec_.q_sensor, seed_ * 2 + 0);
  qd_sensor_.emplace(spec_.qd_sensor, seed_ * 2 + 1);
  vel_filter_ = spec_.filter_velocity ? ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s) : ctrl::SecondOrderLowPass();
  tau_filter_ = spec_.filter_torque ? ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s) : ctrl::SecondOrderLowPass();
}

// Plant: Bullet, or the RK4 reference over the same equation of motion, at the given state.
void RodCaseSim::build_plant(double q_rad, double qd_rad_s) {
  const Eigen::Vector3d g(0.0, 0.0, -spec_.gravity_mps2);
  truth_ = physics::single_dof_dynamics(*model_, Eigen::Isometry3d::Identity(), g);
  predicted_ = physics::single_dof_dynamics(*model_, Eigen::Isometry3d::Identity(), g,
                                            {{spec_.tip_link, 1.0 + spec_.gcomp_mass_error}});
  world_.reset();
  rk4_.reset();
  if (spec_.engine == RodEngine::kBullet) {
    physics::WorldOptions wo;
    wo.dt_s = spec_.dt_s;
    wo.gravity_mps2 = g;
    world_ = std::make_unique<physics::World>(wo);
    physics::BodyOptions bo;
    bo.fixed_base = true;
    bo.collisions = false;  // nothing to touch: the rig stands alone
    world_->add_body(model_, bo);
    qv_[0] = q_rad;
    qdv_[0] = qd_rad_s;
    world_->set_joint_state(0, qv_, qdv_);
  } else {
    rk4_ = std::make_unique<physics::Rk4SingleDof>(truth_);
    rk4_->q_rad = q_rad;
    rk4_->qd_rad_s = qd_rad_s;
  }
}

double RodCaseSim::q_rad() const {
  if (world_) return world_->joint_positions(0)[0];
  return rk4_->q_rad;
}

void RodCaseSim::check_state(double t_s, double q, double qd) const {
  if (!std::isfinite(q) || !std::isfinite(qd) || std::abs(qd) > 1e3) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "case '%s': simulation diverged at t = %.3f s, joint '%s': q = %g rad, qd = %g rad/s",
                  case_.name.c_str(), t_s, model_->joints[model_->dof_joints[0]].name.c_str(), q, qd);
    throw SimulationError(buf);
  }
}

const RodSample& RodCaseSim::step() {
  const std::int64_t i = tick_;
  const double t = rod_sample_time(spec_, i);
  double q, qd;
  if (world_) {
    world_->joint_positions(0, qv_);
    world_->joint_velocities(0, qdv_);
    q = qv_[0];
    qd = qdv_[0];
  } else {
    q = rk4_->q_rad;
    qd = rk4_->qd_rad_s;
  }
  check_state(t, q, qd);
  RodSample& s = sample_;
  s.t_s = t;
  s.q_rad = q;
  s.qd_rad_s = qd;
  s.q_meas_rad = q_sensor_->measure(q);
  s.qd_meas_rad_s = qd_sensor_->measure(qd);
  if (spec_.filter_velocity) s.qd_meas_rad_s = vel_filter_.step(s.qd_meas_rad_s);
  const bool stepped = spec_.reference == RodReference::kStep && t >= spec_.step_time_s;
  s.q_des_rad = stepped ? spec_.q_des_rad + spec_.step_rad : spec_.q_des_rad;
  s.dq_rad = s.q_des_rad - s.q_meas_rad;
  s.dqd_rad_s = -s.qd_meas_rad_s;
  const ctrl::ImpedanceTorque law = case_.law.torque(s.dq_rad, s.dqd_rad_s);
  s.tau_spring_Nm = law.spring_Nm;
  s.tau_damping_Nm = law.damping_Nm;
  s.tau_controller_Nm = law.total_Nm();
  if (spec_.filter_torque) s.tau_controller_Nm = tau_filter_.step(s.tau_controller_Nm);
  s.tau_gcomp_Nm = spec_.gravity_compensation ? -predicted_.gravity_torque_Nm(s.q_meas_rad) : 0.0;
  s.tau_gravity_Nm = truth_.gravity_torque_Nm(q);
  s.tau_ext_Nm = spec_.excitation == RodExcitation::kChirp     ? spec_.chirp.value(t)
                 : spec_.excitation == RodExcitation::kImpulse ? spec_.pulse.value(t)
                                                               : 0.0;
  double tau = s.tau_controller_Nm + s.tau_gcomp_Nm + s.tau_ext_Nm;
  if (spec_.torque_limit_Nm > 0.0) tau = std::clamp(tau, -spec_.torque_limit_Nm, spec_.torque_limit_Nm);
  s.tau_applied_Nm = tau;
  if (world_) {
    tauv_[0] = tau;
    world_->set_joint_torques(0, tauv_);
    world_->step();
  } else {
    rk4_->step(spec_.dt_s, tau);
  }
  ++tick_;
  return s;
}

void RodCaseSim::set_spec(const RodSpec& spec) {
  const bool sensors_changed = spec.q_sensor.noise_std != spec_.q_sensor.noise_std ||
                               spec.q_sensor.quantum != spec_.q_sensor.quantum ||
                               spec.qd_sensor.noise_std != spec_.qd_sensor.noise_std;
  const bool filter_changed = spec.filter.cutoff_rad_s != spec_.filter.cutoff_rad_s ||
                              spec.filter.damping != spec_.filter.damping;
  const bool vel_on = spec.filter_velocity && (!spec_.filter_velocity || filter_changed);
  const bool tau_on = spec.filter_torque && (!spec_.filter_torque || filter_changed);
  const bool gcomp_changed = spec.gcomp_mass_error != spec_.gcomp_mass_error;
  spec_ = spec;
  spec_.cases.clear();
  if (sensors_changed) {
    q_sensor_.emplace(spec_.q_sensor, seed_ * 2 + 0);
    qd_sensor_.emplace(spec_.qd_sensor, seed_ * 2 + 1);
  }
  if (vel_on) vel_filter_ = ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s);
  if (tau_on) tau_filter_ = ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s);
  if (gcomp_changed) {
    predicted_ = physics::single_dof_dynamics(*model_, Eigen::Isometry3d::Identity(),
                                              Eigen::Vector3d(0.0, 0.0, -spec_.gravity_mps2),
                                              {{spec_.tip_link, 1.0 + spec_.gcomp_mass_error}});
  }
}

void RodCaseSim::set_model(std::shared_ptr<const physics::RobotModel> model, double tip_mass_kg) {
  double q = spec_.q_des_rad, qd = 0.0;
  if (world_) {
    world_->joint_positions(0, qv_);
    world_->joint_velocities(0, qdv_);
    q = qv_[0];
    qd = qdv_[0];
  } else if (rk4_) {
    q = rk4_->q_rad;
    qd = rk4_->qd_rad_s;
  }
  model_ = std::move(model);
  case_.tip_mass_kg = tip_mass_kg;
  build_plant(q, qd);
}

}  // namespace phd::exp
