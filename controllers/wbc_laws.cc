// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/wbc_laws.h"

#include <cmath>
#include <stdexcept>

namespace phd::ctrl {

const char* to_string(JointLawType type) {
  switch (type) {
    case JointLawType::Pd: return "pd";
    case JointLawType::Phd: return "phd";
    case JointLawType::MassDependentDamping: return "mass_dependent_damping";
  }
  return "?";
}

JointLawType joint_law_type_from_string(const std::string& name) {
  if (name == "pd") return JointLawType::Pd;
  if (name == "phd") return JointLawType::Phd;
  if (name == "mass_dependent_damping") return JointLawType::MassDependentDamping;
  throw std::invalid_argument("law type: expected one of pd, phd, mass_dependent_damping, got '" + name + "'");
}

void JointLawParams::validate(int n_joints, const std::string& where, bool acceleration_level) const {
  auto fail = [&](const std::string& what) { throw std::invalid_argument(where + "." + what); };
  if (acceleration_level && type == JointLawType::MassDependentDamping) {
    fail("type: expected pd or phd at the acceleration level (eq. 21/23), got mass_dependent_damping");
  }
  auto check_each = [&](const auto& v, const char* name) {
    if (static_cast<int>(v.size()) != n_joints) {
      fail(std::string(name) + ": expected " + std::to_string(n_joints) + " entries (one per joint), got " +
           std::to_string(v.size()));
    }
    for (int j = 0; j < n_joints; ++j) {
      try {
        v[j].validate();
      } catch (const std::invalid_argument& e) {
        fail(std::string(name) + "[" + std::to_string(j) + "]." + e.what());
      }
    }
  };
  if (type == JointLawType::Phd) {
    check_each(phd, "phd");
  } else {
    check_each(pd, "pd");
  }
  if (type == JointLawType::MassDependentDamping) {
    if (!(std::isfinite(mdd_zeta) && mdd_zeta > 0.0)) {
      fail("mdd_zeta: expected a finite number > 0, got " + std::to_string(mdd_zeta));
    }
    for (int j = 0; j < n_joints; ++j) {
      if (!(pd[j].k_Nm_per_rad > 0.0)) {
        fail("pd[" + std::to_string(j) + "].k_Nm_per_rad: expected > 0 for mass_dependent_damping (K must be "
             "positive definite), got " + std::to_string(pd[j].k_Nm_per_rad));
      }
    }
  }
}

JointLawParams JointLawParams::uniform_pd(int n_joints, double k, double b) {
  JointLawParams p;
  p.type = JointLawType::Pd;
  p.pd.assign(n_joints, PdParams{k, b});
  return p;
}

JointLawParams JointLawParams::uniform_phd(int n_joints, const PhdParams& phd) {
  JointLawParams p;
  p.type = JointLawType::Phd;
  p.phd.assign(n_joints, phd);
  return p;
}

void joint_law_feedback(const JointLawParams& law, const Eigen::VectorXd& dq, const Eigen::VectorXd& dqd,
                        Eigen::VectorXd& out_spring, Eigen::VectorXd& out_damping) {
  const Eigen::Index n = dq.size();
  out_spring.resize(n);
  out_damping.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    ImpedanceTorque t;
    switch (law.type) {
      case JointLawType::Pd: t = pd_torque(law.pd[j], dq[j], dqd[j]); break;
      case JointLawType::Phd: t = phd_torque(law.phd[j], dq[j], dqd[j]); break;
      case JointLawType::MassDependentDamping: t = {law.pd[j].k_Nm_per_rad * dq[j], 0.0}; break;
    }
    out_spring[j] = t.spring_Nm;
    out_damping[j] = t.damping_Nm;
  }
}

}  // namespace phd::ctrl
