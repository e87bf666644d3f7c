# SPDX-License-Identifier: BSD-3-Clause
# phdlab.Session: the numbers of phdlab.run tick for tick, live changes, a Python law, snapshots.
import struct

import numpy as np
import pytest

import phdlab

SHORT = {"sim.duration_s": 3.0}


def test_session_equals_run_tick_for_tick():
    r = phdlab.run("rod_chirp", set=SHORT)
    s = phdlab.Session("rod_chirp", set=SHORT)
    assert s.cases == [c.name for c in r.cases] and s.kind == "rod"
    assert s.total_ticks == len(r.cases[0].timeseries["t_s"]) and s.time_s == 0.0
    rows = []
    while not s.done:
        s.step(1)
        rows.append(s.samples())
    rows = np.array(rows)  # [ticks, cases, channels]
    for c, case in enumerate(r.cases):
        for j, name in enumerate(s.channels):
            np.testing.assert_array_equal(rows[:, c, j], case.timeseries[name], err_msg=name)
    assert s.time_s == r.cases[0].timeseries["t_s"][-1]
    assert s.sample("pd_m4.56kg")["q_rad"] == r["pd_m4.56kg"].timeseries["q_rad"][-1]
    assert s.value(0, "tau_applied_Nm") == s.sample(0).array[s.channels.index("tau_applied_Nm")]


def test_set_applies_from_the_next_tick_and_reset():
    s = phdlab.Session("rod_chirp", set=SHORT)
    s.step(500)
    s.set("controller.phd.beta", 0.1)
    s.step(1)
    sample = s.sample("phd_m0.66kg")
    dq, dqd = sample["dq_rad"], sample["dqd_rad_s"]
    assert sample["tau_controller_Nm"] == phdlab.laws.phd(dq, dqd, k=20.0, beta=0.1, n=0.0, d=0.0005)
    assert "beta = 0.1" in s.resolved_toml
    s.reset()
    assert s.tick == 0 and s.time_s == 0.0


def test_python_pd_equals_builtin_pd_over_10_s():
    settings = {"sim.duration_s": 10.0, "cases.controllers": ["pd"], "controller.pd.b": 0.4,
                "robot.tip_masses_kg": [0.66, 4.56]}
    builtin = phdlab.Session("rod_chirp", set=settings)
    mine = phdlab.Session("rod_chirp", set=settings)
    calls = []

    def pd(dq, dqd, t):
        calls.append(t)
        return 20.0 * dq + 0.4 * dqd

    mine.set_law(0, pd)
    mine.set_law("pd_m4.56kg", lambda dq, dqd, t: 20.0 * dq + 0.4 * dqd)
    col = {c: i for i, c in enumerate(builtin.channels)}
    worst = 0.0
    while not builtin.done:
        builtin.step(100)
        mine.step(100)
        a, b = builtin.samples(), mine.samples()
        for name in ("q_rad", "qd_rad_s", "tau_controller_Nm", "tau_applied_Nm"):
            worst = max(worst, float(np.max(np.abs(a[:, col[name]] - b[:, col[name]]))))
        assert np.all(np.isnan(b[:, col["tau_spring_Nm"]]))
    assert worst <= 1e-12
    assert len(calls) == 10000 and calls[1] == pytest.approx(0.001)
    assert mine.time_s == builtin.time_s == pytest.approx(9.999)


def test_python_law_survives_reset_and_can_be_removed():
    s = phdlab.Session("rod_chirp", set={"sim.duration_s": 3.0, "cases.controllers": ["phd"],
                                         "robot.tip_masses_kg": [0.66]})
    s.set_law(0, lambda dq, dqd, t: 1.25)
    s.step(3)
    assert s.sample(0)["tau_controller_Nm"] == 1.25
    s.reset()
    s.step(1)
    assert s.sample(0)["tau_controller_Nm"] == 1.25
    s.set_law(0, None)
    s.step(1)
    assert s.sample(0)["tau_spring_Nm"] == s.sample(0)["tau_spring_Nm"]  # the file's law again: not NaN


def test_exception_in_a_python_law_propagates():
    s = phdlab.Session("rod_chirp", set={"sim.duration_s": 3.0})

    def bad(dq, dqd, t):
        raise ZeroDivisionError("my law")

    s.set_law(0, bad)
    with pytest.raises(ZeroDivisionError, match="my law"):
        s.step(5)
    assert s.tick == 0


def test_snapshot_writes_a_png(tmp_path):
    s = phdlab.Session("rod_chirp", set=SHORT)
    s.step(300)
    path = s.snapshot(tmp_path / "scene.png", width=320, height=240)
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert struct.unpack(">II", data[16:24]) == (320, 240)


def test_draco_session_steps():
    s = phdlab.Session("draco_stand", set={"sim.duration_s": 0.1})
    s.step(10)
    assert s.kind == "draco" and s.tick == 10 and s.samples().shape == (len(s.cases), len(s.channels))
