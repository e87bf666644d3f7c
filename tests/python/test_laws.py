# SPDX-License-Identifier: BSD-3-Clause
# phdlab.laws: the C++ laws over numpy arrays. Checked against the paper's equations written out in
# numpy (same operations, so equal bit for bit) and against the torques the simulation itself computed.
import numpy as np
import pytest

import phdlab
from phdlab import laws

rng = np.random.default_rng(16)
DQ = rng.normal(0.0, 0.2, 5000)
DQD = rng.normal(0.0, 2.0, 5000)
DQD[:50] = 0.0  # the sign and d = 0 branches


def test_pd():
    spring, damping = laws.pd(DQ, DQD, k=20.0, b=0.37, parts=True)
    np.testing.assert_array_equal(spring, 20.0 * DQ)
    np.testing.assert_array_equal(damping, 0.37 * DQD)
    np.testing.assert_array_equal(laws.pd(DQ, DQD, k=20.0, b=0.37), 20.0 * DQ + 0.37 * DQD)


@pytest.mark.parametrize("d", [5e-4, 0.0])
def test_phd_eq10(d):
    k, beta, n = 20.0, 0.3, 0.01
    spring, damping = laws.phd(DQ, DQD, k=k, beta=beta, n=n, d=d, parts=True)
    denom = np.abs(DQD) + d
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(denom > 0.0, DQD / denom, 0.0)
    np.testing.assert_array_equal(spring, k * DQ)
    np.testing.assert_array_equal(damping, (k * beta * np.abs(DQ) + n) * ratio)


def test_hyperbola_eq7():
    k, beta, lam = 20.0, 0.3, 0.02
    damping = laws.hyperbola(DQ, DQD, k=k, beta=beta, lambda_=lam, parts=True)[1]
    bkq = beta * k * DQ
    np.testing.assert_array_equal(damping, np.sign(DQD) * np.sqrt(lam + bkq * bkq))


def test_reid_eq8():
    k, eta = 20.0, 0.19
    damping = laws.reid(DQ, DQD, k=k, eta=eta, parts=True)[1]
    np.testing.assert_array_equal(damping, k * np.sign(DQ * DQD) * eta * np.pi / 2.0 * DQ)


def test_broadcasting_and_scalars():
    assert laws.pd(0.1, -1.0, k=10.0, b=2.0) == pytest.approx(-1.0, abs=1e-15)
    grid = laws.phd(DQ[:7, None], DQD[None, :5])
    assert grid.shape == (7, 5)
    assert grid[3, 4] == laws.phd(DQ[3], DQD[4])


def test_parameters_are_checked():
    with pytest.raises(phdlab.InputError, match="beta"):
        laws.phd(DQ, DQD, beta=1.0)
    with pytest.raises(phdlab.InputError, match="k_Nm_per_rad"):
        laws.pd(DQ, DQD, k=-1.0)
    assert laws.nominal_zeta("phd", 0.19, beta=0.3) == pytest.approx(0.3 / np.pi)
    assert laws.nominal_zeta("pd", 0.19, k=20.0, b=0.365) == pytest.approx(0.365 / (2 * np.sqrt(20.0 * 0.19)))


@pytest.mark.parametrize("controller,law", [
    ("phd", lambda dq, dqd: laws.phd(dq, dqd, k=20.0, beta=0.3, n=0.0, d=0.0005)),
    ("pd", lambda dq, dqd: laws.pd(dq, dqd, k=20.0, b=0.4)),
])
def test_equal_to_the_simulations_own_torques(controller, law):
    # The session's samples hold the dq, dqd the law saw and the torque parts it gave (no torque filter).
    s = phdlab.Session("rod_chirp", set={"sim.duration_s": 3.0, "cases.controllers": [controller],
                                         "robot.tip_masses_kg": [0.66], "controller.pd.b": 0.4})
    rows = []
    while not s.done:
        s.step(1)
        rows.append(s.samples()[0])
    rows = np.array(rows)
    col = {c: i for i, c in enumerate(s.channels)}
    tau = law(rows[:, col["dq_rad"]], rows[:, col["dqd_rad_s"]])
    np.testing.assert_array_equal(tau, rows[:, col["tau_spring_Nm"]] + rows[:, col["tau_damping_Nm"]])
    np.testing.assert_array_equal(tau, rows[:, col["tau_controller_Nm"]])
