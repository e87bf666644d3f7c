# SPDX-License-Identifier: BSD-3-Clause
"""Damping ratio over inertia, PD against PHD (the paper's Fig. 5 claim as a curve).

PD's damping ratio falls as 1/sqrt(J) when the load grows; PHD's hysteretic damping (eq. 10) keeps
zeta = beta/pi whatever the inertia. One run of rod_chirp over several tip masses identifies both from
the chirp response (eq. 13 fit) and the loops at resonance (eq. 14), and plots them.

    PYTHONPATH=build/python python3 examples/python/zeta_over_inertia.py --out zeta.png [--quick]
"""
import argparse

import matplotlib

matplotlib.use("Agg")  # headless: write the figure, open no window
import matplotlib.pyplot as plt
import numpy as np

import phdlab


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="zeta_over_inertia.png", help="PNG to write")
    ap.add_argument("--quick", action="store_true", help="three tip masses and a 30 s chirp (for tests)")
    args = ap.parse_args()

    masses_kg = [0.66, 2.0, 4.56] if args.quick else [0.3, 0.66, 1.2, 2.0, 3.0, 4.56]
    settings = {"robot.tip_masses_kg": masses_kg}
    if args.quick:
        settings["sim.duration_s"] = 30.0
    result = phdlab.run("rod_chirp", set=settings)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    print("%-12s %10s %10s %10s %10s" % ("case", "J_kgm2", "nominal", "zeta_frf", "zeta_loop"))
    for controller, colour in (("phd", "tab:red"), ("pd", "tab:blue")):
        cases = [c for c in result.summary["cases"] if c["controller"] == controller]
        J = np.array([c["inertia_kgm2"] for c in cases])
        for c in cases:
            print("%-12s %10.4f %10.4f %10.4f %10.4f" % (c["name"], c["inertia_kgm2"], c["nominal_zeta"], c["zeta_frf"],
                                                      c["zeta_loop"]))
        ax.plot(J, [c["zeta_frf"] for c in cases], "o-", color=colour, label=controller.upper() + ", FRF fit (eq. 13)")
        ax.plot(J, [c["zeta_loop"] for c in cases], "s--", color=colour, alpha=0.6, label=controller.upper() + ", loops (eq. 14)")
        ax.plot(J, [c["nominal_zeta"] for c in cases], ":", color=colour, label=controller.upper() + ", design")
    ax.set_xscale("log")
    ax.set_xlabel("inertia about the joint J [kg m$^2$]")
    ax.set_ylabel("damping ratio $\\zeta$")
    ax.set_title("PD's damping falls as 1/sqrt(J); PHD's stays at beta/pi")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
