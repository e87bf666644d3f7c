"""Benchmark of the Python module (figures for the README's "Python" section; not part of the tests).

    PYTHONPATH=build/python /usr/bin/python3 tests/python/bench.py [--build build] [--repeat 5]

1. phdlab.run against the command line on the same experiment (rod_chirp, one job, no figures, the
   same output folder written): the median wall time of each, and in memory (out=None).
2. Session.step(1) overhead: the time per call of step(1) minus the time per tick inside step(10000).
3. A Python law's cost: the time per tick with a Python PD law on one case minus the built-in law's.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--experiment", default="rod_chirp")
    args = ap.parse_args()
    build = os.path.abspath(args.build)
    sys.path.insert(0, os.path.join(build, "python"))
    import phdlab

    scratch = tempfile.mkdtemp(prefix="phdlab-bench-")
    try:
        out = os.path.join(scratch, "out")
        cli = [os.path.join(build, "bin", "phdlab"), "run", args.experiment, "--jobs", "1", "--quiet", "--no-figures",
               "--out", out]
        cli_med, cli_min = median_time(lambda: subprocess.run(cli, check=True, stdout=subprocess.DEVNULL), args.repeat)
        py_med, py_min = median_time(lambda: phdlab.run(args.experiment, jobs=1, out=out, figures=False), args.repeat)
        mem_med, mem_min = median_time(lambda: phdlab.run(args.experiment, jobs=1), args.repeat)
        print("run %s, --jobs 1, no figures (median of %d, min in brackets):" % (args.experiment, args.repeat))
        print("  command line (files)     %.3f s (%.3f)" % (cli_med, cli_min))
        print("  phdlab.run(out=dir)      %.3f s (%.3f)  %+.1f %%" % (py_med, py_min, 100 * (py_med / cli_med - 1)))
        print("  phdlab.run(out=None)     %.3f s (%.3f)  %+.1f %%" % (mem_med, mem_min, 100 * (mem_med / cli_med - 1)))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

    one_case = {"sim.duration_s": 600.0, "cases.controllers": ["pd"], "controller.pd.b": 0.4,
                "robot.tip_masses_kg": [0.66]}
    n = 20000

    def per_tick_bulk(session):
        t0 = time.perf_counter()
        session.step(n)
        return (time.perf_counter() - t0) / n

    def per_tick_single(session):
        step = session.step
        t0 = time.perf_counter()
        for _ in range(n):
            step(1)
        return (time.perf_counter() - t0) / n

    bulk = min(per_tick_bulk(phdlab.Session("rod_chirp", set=one_case)) for _ in range(3))
    single = min(per_tick_single(phdlab.Session("rod_chirp", set=one_case)) for _ in range(3))
    print("Session.step on rod_chirp, one case (best of 3 x %d ticks):" % n)
    print("  step(%d)            %.3f us per tick" % (n, bulk * 1e6))
    print("  step(1) per call        %.3f us  -> overhead %.3f us per call" % (single * 1e6, (single - bulk) * 1e6))

    def with_law():
        s = phdlab.Session("rod_chirp", set=one_case)
        s.set_law(0, lambda dq, dqd, t: 20.0 * dq + 0.4 * dqd)
        return s

    law = min(per_tick_bulk(with_law()) for _ in range(3))
    print("  Python PD law, step(%d) %.3f us per tick -> the law costs %.3f us per call" % (n, law * 1e6,
                                                                                           (law - bulk) * 1e6))


if __name__ == "__main__":
    main()
