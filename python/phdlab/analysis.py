# SPDX-License-Identifier: BSD-3-Clause
"""Analysis of recorded signals (experiments/analysis.h) on your own data, e.g. a measured hardware log.

    frf(u, y, dt_s, f_lo_hz, f_hi_hz)      H(f) = Y(f)/U(f) on the bins inside [f_lo, f_hi]
    fit_eq13(frf, f_lo_hz, f_hi_hz)        H(w) = 1/(k - J w^2 + j(b w + h)),  zeta = b/(2 sqrt(kJ)) + h/(2k)
    loop_zeta(dt_s, disp, tau, k, f_res)   eq. 14 on the loops the response made near f_res:
                                           per cycle zeta = E/(2 pi k q_m^2), E the loop area of tau over disp

These are the functions `phdlab run` analyses a rod case with, so a run's own time series give its
summary's numbers back (see tests/python/test_analysis.py).
"""

import numpy as _np

from . import _core

__all__ = ["frf", "fit_eq13", "Eq13Fit", "response_cycles", "chirp_cycles", "loop_zeta", "match_pd_damping"]


def _array(x):
    return _np.ascontiguousarray(x, dtype=float)


def frf(input, output, dt_s, f_lo_hz, f_hi_hz):
    """The FRF output/input of two records of the same length sampled every dt_s: a dict with f_hz and h
    (complex) on the bins inside [f_lo_hz, f_hi_hz], resolution_hz (1 / record length), f_lo_hz, f_hi_hz."""
    return _core.compute_frf(_array(input), _array(output), float(dt_s), float(f_lo_hz), float(f_hi_hz))


class Eq13Fit:
    """The eq. 13 fit: k [N m/rad], J [kg m^2], b [N m s/rad], h [N m/rad], zeta, zeta_msd,
    zeta_hysteretic, natural_frequency_hz, rms_log_error, bins; model(f_hz) is the fitted H (complex)."""

    def __init__(self, d):
        self.__dict__.update(d)

    def model(self, f_hz):
        return _core.complex_stiffness_model(self.k, self.J, self.b, self.h, _array(f_hz))

    def as_dict(self):
        return dict(self.__dict__)

    def __repr__(self):
        return "Eq13Fit(k=%.6g, J=%.6g, b=%.6g, h=%.6g, zeta=%.6g)" % (self.k, self.J, self.b, self.h, self.zeta)


def fit_eq13(frf_or_f_hz, h=None, f_lo_hz=None, f_hi_hz=None):
    """Fits eq. 13 to an FRF over [f_lo_hz, f_hi_hz]: fit_eq13(frf_dict, f_lo_hz=..., f_hi_hz=...) or
    fit_eq13(f_hz, h, f_lo_hz, f_hi_hz). Returns an Eq13Fit."""
    if isinstance(frf_or_f_hz, dict):
        f_hz, h = frf_or_f_hz["f_hz"], frf_or_f_hz["h"]
        if f_lo_hz is None:
            f_lo_hz = frf_or_f_hz.get("f_lo_hz")
        if f_hi_hz is None:
            f_hi_hz = frf_or_f_hz.get("f_hi_hz")
    else:
        f_hz = frf_or_f_hz
    if h is None or f_lo_hz is None or f_hi_hz is None:
        raise TypeError("fit_eq13: expected an FRF (f_hz and h) and the band f_lo_hz, f_hi_hz")
    return Eq13Fit(_core.fit_complex_stiffness(_array(f_hz), _np.ascontiguousarray(h, dtype=complex), float(f_lo_hz),
                                               float(f_hi_hz)))


def response_cycles(dt_s, disp_rad, tau_Nm, k, min_swing_rad=None):
    """Cycles of the response itself, upward zero crossing to the next of disp about its mean (with
    hysteresis min_swing_rad; default 5 % of the largest |disp|, as the rod analysis). Returns a dict of
    arrays begin, end (sample indices), f_hz (1/period), energy_J, amplitude_rad, zeta."""
    disp = _array(disp_rad)
    if min_swing_rad is None:
        min_swing_rad = 0.05 * float(_np.max(_np.abs(disp))) if disp.size else 0.0
    return _core.response_cycles(float(dt_s), disp, _array(tau_Nm), float(k), float(min_swing_rad))


def chirp_cycles(chirp, dt_s, disp_rad, tau_Nm, k):
    """Cycles of a chirp response, one per 2 pi of the chirp phase. chirp: a dict with f0_hz, f1_hz,
    duration_s and optionally start_s (eq. 12)."""
    return _core.chirp_cycles(float(chirp["f0_hz"]), float(chirp["f1_hz"]), float(chirp["duration_s"]),
                              float(chirp.get("start_s", 0.0)), float(dt_s), _array(disp_rad), _array(tau_Nm), float(k))


def loop_zeta(dt_s, disp_rad, tau_Nm, k, f_res_hz, rel_band=0.15, min_relative_amplitude=0.5, min_swing_rad=None,
              cycles=None):
    """Eq. 14: the mean zeta of the response's cycles at resonance (frequency within +-rel_band of f_res_hz,
    amplitude at least min_relative_amplitude of the largest cycle). Returns (zeta, cycles_used); zeta is
    NaN when no cycle qualifies. cycles: reuse response_cycles' (or chirp_cycles') result."""
    if cycles is None:
        cycles = response_cycles(dt_s, disp_rad, tau_Nm, k, min_swing_rad)
    return _core.loop_zeta(cycles, float(f_res_hz), float(rel_band), float(min_relative_amplitude))


def match_pd_damping(frf, k, J, f_lo_hz, f_hi_hz):
    """The PD damping b [N m s/rad] whose |1/(k - J w^2 + j b w)| best matches |H| over the band."""
    return _core.match_pd_damping(_array(frf["f_hz"]), _np.ascontiguousarray(frf["h"], dtype=complex), float(k),
                                  float(J), float(f_lo_hz), float(f_hi_hz))
