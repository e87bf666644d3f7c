# SPDX-License-Identifier: BSD-3-Clause
"""The joint impedance laws of controllers/impedance.h over numpy arrays (each element by the C++ law).

    dq  = q_des - q     [rad]     displacement error
    dqd = qd_des - qd   [rad/s]   velocity error

    pd         tau = k dq + b dqd
    phd        tau = k dq + (k beta |dq| + n) dqd / (|dqd| + d)          eq. 10
    hyperbola  tau = k dq + sign(dqd) sqrt(lambda_ + (beta k dq)^2)       eq. 7
    reid       tau = k dq + k sign(dq dqd) eta pi/2 dq                    eq. 8 (non-causal)

Each function broadcasts dq and dqd as numpy does and returns the torque [N m]; parts=True returns
(spring, damping) instead. Parameters are checked as the experiment reader checks them (InputError).
"""

import numpy as _np

from . import _core

__all__ = ["pd", "phd", "hyperbola", "reid", "nominal_zeta"]


def _law(kind, params, dq, dqd, parts):
    spring, damping = _core.law_torque(kind, params, _np.asarray(dq, dtype=float), _np.asarray(dqd, dtype=float))
    return (spring, damping) if parts else spring + damping


def pd(dq, dqd, k=20.0, b=1.0, parts=False):
    """PD: k [N m/rad], b [N m s/rad]."""
    return _law("pd", {"k": k, "b": b}, dq, dqd, parts)


def phd(dq, dqd, k=20.0, beta=0.3, n=0.0, d=1e-3, parts=False):
    """PHD (eq. 10): k [N m/rad], beta in [0, 1), n [N m], d [rad/s]."""
    return _law("phd", {"k": k, "beta": beta, "n": n, "d": d}, dq, dqd, parts)


def hyperbola(dq, dqd, k=20.0, beta=0.3, lambda_=0.0, parts=False):
    """Hyperbola (eq. 7): k [N m/rad], beta in [0, 1), lambda_ [N^2 m^2]."""
    return _law("hyperbola", {"k": k, "beta": beta, "lambda_": lambda_}, dq, dqd, parts)


def reid(dq, dqd, k=20.0, eta=0.6 / _np.pi, parts=False):
    """Reid (eq. 8): k [N m/rad], eta in [0, 2/pi)."""
    return _law("reid", {"k": k, "eta": eta}, dq, dqd, parts)


def nominal_zeta(kind, inertia_kgm2, **params):
    """The damping ratio a law is designed for on inertia J [kg m^2]: b/(2 sqrt(kJ)) for PD, beta/pi for
    PHD and the hyperbola (lambda_ = 0), eta/2 for Reid. kind: "pd", "phd", "hyperbola" or "reid"."""
    return _core.nominal_zeta(kind, params, float(inertia_kgm2))
