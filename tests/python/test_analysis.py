# SPDX-License-Identifier: BSD-3-Clause
# phdlab.analysis on a run's own time series gives the run's summary back bit for bit: the FRF, the
# eq. 13 fit and the eq. 14 loop zeta are the functions the rod analysis calls.
import numpy as np
import pytest

import phdlab
from phdlab import analysis


@pytest.fixture(scope="module")
def run10():
    return phdlab.run("rod_chirp", set={"sim.duration_s": 10.0, "sensor.q_noise_rad": 1e-5})


@pytest.mark.parametrize("case", ["phd_m0.66kg", "pd_m4.56kg"])
def test_frf_fit_and_loop_zeta_equal_the_summary(run10, case):
    c = run10[case]
    ts, s = c.timeseries, c.summary
    dt_s = ts["t_s"][1] - ts["t_s"][0]
    frf = analysis.frf(ts["tau_chirp_Nm"], ts["q_meas_rad"] - ts["q_des_rad"], dt_s, 0.05, 5.0)
    np.testing.assert_array_equal(frf["f_hz"], c.frf["f_hz"])
    np.testing.assert_array_equal(frf["h"], c.frf["h"])
    assert frf["resolution_hz"] == s["frf"]["resolution_hz"]
    fit = analysis.fit_eq13(frf, f_lo_hz=s["fit"]["band_hz"][0], f_hi_hz=s["fit"]["band_hz"][1])
    for key in ("k", "J", "b", "h", "zeta_msd", "zeta_hysteretic", "natural_frequency_hz", "rms_log_error", "bins"):
        assert getattr(fit, key) == s["fit"][key], key
    assert fit.zeta == s["zeta_frf"]
    np.testing.assert_array_equal(fit.model(frf["f_hz"]), c.frf["fit"])
    k = s["law"]["k_Nm_per_rad"]
    zeta, used = analysis.loop_zeta(dt_s, ts["dq_rad"], ts["tau_controller_Nm"], k, fit.natural_frequency_hz, rel_band=0.15)
    assert (zeta, used) == (s["zeta_loop"], s["loop_cycles_used"])
    chirp = {"f0_hz": 0.05, "f1_hz": 5.0, "duration_s": 10.0}
    cycles = analysis.chirp_cycles(chirp, dt_s, ts["dq_rad"], ts["tau_controller_Nm"], k)
    np.testing.assert_array_equal(cycles["zeta"], c.cycles["zeta"])


def test_match_pd_damping_and_bad_input(run10):
    phd = run10["phd_m0.66kg"]
    pd = run10["pd_m0.66kg"].summary
    b = analysis.match_pd_damping(phd.frf, pd["law"]["k_Nm_per_rad"], phd.summary["inertia_kgm2"], 0.1, 4.0)
    assert b == pd["law"]["b_Nms_per_rad"]
    with pytest.raises(ValueError):
        analysis.frf(np.zeros(10), np.zeros(11), 0.001, 0.05, 5.0)
    with pytest.raises(ValueError):
        analysis.frf(np.zeros(100), np.zeros(100), 0.001, 600.0, 700.0)  # an empty band
