# SPDX-License-Identifier: BSD-3-Clause
"""Fitting eq. 13 to a recorded log: FRF, complex-stiffness fit and loop damping from a CSV time series.

The log is any CSV with a header: a time column and the excitation torque and joint angle columns (a
measured hardware log, or PHD Lab's own <case>/timeseries.csv). Without --log, rod_hardware (noise,
filter, torque limit, gravity error: a log as a real rig would give it) is run first to make one.

    PYTHONPATH=build/python python3 examples/python/fit_eq13_log.py --out bode.png
    python3 examples/python/fit_eq13_log.py --log my_rig.csv --input tau_Nm --output q_rad --k 20
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import phdlab
from phdlab import analysis


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--log", help="CSV log (default: run rod_hardware and use its timeseries.csv)")
    ap.add_argument("--time", default="t_s", help="time column [s]")
    ap.add_argument("--input", default="tau_chirp_Nm", help="excitation torque column [N m]")
    ap.add_argument("--output", default="q_meas_rad", help="measured joint angle column [rad]")
    ap.add_argument("--torque", default="tau_controller_Nm", help="controller torque column for eq. 14 [N m]")
    ap.add_argument("--k", type=float, default=20.0, help="the controller's stiffness for eq. 14 [N m/rad]")
    ap.add_argument("--band", type=float, nargs=2, default=[0.1, 3.0],
                    help="fit band [Hz] (rod_hardware's: above 3 Hz its filter and noise dominate)")
    ap.add_argument("--workdir", default=".", help="where the generated log goes")
    ap.add_argument("--out", default="fit_eq13.png", help="Bode plot PNG to write")
    args = ap.parse_args()

    path = args.log
    if path is None:
        run = phdlab.run("rod_hardware", out=os.path.join(args.workdir, "rod_hardware_log"), figures=False)
        path = os.path.join(run.out, run.cases[0].name, "timeseries.csv")
    log = np.genfromtxt(path, delimiter=",", names=True)
    t = log[args.time]
    dt_s = float(np.median(np.diff(t)))
    u, y = log[args.input], log[args.output] - np.mean(log[args.output][: max(1, int(1.0 / dt_s))])

    frf = analysis.frf(u, y, dt_s, f_lo_hz=0.05, f_hi_hz=5.0)
    fit = analysis.fit_eq13(frf, f_lo_hz=args.band[0], f_hi_hz=args.band[1])
    print("log: %s (%d samples at %g s)" % (path, len(t), dt_s))
    print("eq. 13 fit: k = %.4g N m/rad, J = %.4g kg m^2, b = %.4g N m s/rad, h = %.4g N m/rad" % (fit.k, fit.J, fit.b, fit.h))
    print("            zeta = %.4f (viscous %.4f + hysteretic %.4f), f_n = %.3f Hz, rms log error %.3g" %
          (fit.zeta, fit.zeta_msd, fit.zeta_hysteretic, fit.natural_frequency_hz, fit.rms_log_error))
    if args.torque in log.dtype.names:
        disp = -(log[args.output] - np.mean(log[args.output][: max(1, int(1.0 / dt_s))]))
        zeta, used = analysis.loop_zeta(dt_s, disp, log[args.torque], args.k, fit.natural_frequency_hz)
        print("eq. 14 loops at resonance: zeta = %.4f over %d cycles" % (zeta, used))

    f = frf["f_hz"]
    model = fit.model(f)
    fig, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    mag.loglog(f, np.abs(frf["h"]), ".", ms=2, label="log")
    mag.loglog(f, np.abs(model), "-", label="eq. 13 fit, zeta = %.3f" % fit.zeta)
    mag.set_ylabel("|H| [rad/(N m)]")
    mag.legend()
    phase.semilogx(f, np.degrees(np.angle(frf["h"])), ".", ms=2)
    phase.semilogx(f, np.degrees(np.angle(model)), "-")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    for a in (mag, phase):
        a.axvspan(*args.band, color="0.9", zorder=0)
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
