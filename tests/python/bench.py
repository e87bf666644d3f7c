# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark of the Python module (figures for the README's "Python" section; not part of the tests).

    PYTHONPATH=build/python /usr/bin/python3 tests/python/bench.py [--build build] [--repeat 5]

1. phdlab.run against the command line on the same experiment (rod_chirp, one job, no figures, the
   same output folder written): the median wall time of each, and in memory (out=None).
2. Session.step(1) overhead: the time per call of step(1) minus the time per tick inside step(10000).
3. A Python law's cost: the time per tick with a Python PD law on one case minus the built-in law's.
"""
import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import timeit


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
        # Interleaved, so that a change in the machine's load weighs on both alike. CPU time (this
        # process's, or the child's) as well as wall time: on a shared machine it is the steadier figure.
        def cli_run():
            subprocess.run(cli, check=True, stdout=subprocess.DEVNULL)

        runs = {"cli": cli_run, "py": lambda: phdlab.run(args.experiment, jobs=1, out=out, figures=False),
                "mem": lambda: phdlab.run(args.experiment, jobs=1)}
        wall = {k: [] for k in runs}
        cpu = {k: [] for k in runs}
        for _ in range(args.repeat):
            for k, fn in runs.items():
                c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                p0, t0 = time.process_time(), time.perf_counter()
                fn()
                t1, p1 = time.perf_counter(), time.process_time()
                c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                wall[k].append(t1 - t0)
                cpu[k].append((p1 - p0) + (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime))
        med = {k: (statistics.median(wall[k]), statistics.median(cpu[k])) for k in runs}
        print("run %s, --jobs 1, no figures (median of %d: wall time, CPU time):" % (args.experiment, args.repeat))
        labels = {"cli": "command line (files)", "py": "phdlab.run(out=dir)", "mem": "phdlab.run(out=None)"}
        for k in runs:
            print("  %-22s %.3f s %+6.1f %%   CPU %.3f s %+6.1f %%" % (
                labels[k], med[k][0], 100 * (med[k][0] / med["cli"][0] - 1), med[k][1],
                100 * (med[k][1] / med["cli"][1] - 1)))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

    one_case = {"sim.duration_s": 600.0, "cases.controllers": ["pd"], "controller.pd.b": 0.4,
                "robot.tip_masses_kg": [0.66]}
    n = 50000

    # Session figures in this thread's CPU time (the stepping and a Python law run on it).
    def per_tick_bulk(session):
        t0 = time.thread_time()
        session.step(n)
        return (time.thread_time() - t0) / n

    def per_tick_single(session):
        step = session.step
        t0 = time.thread_time()
        for _ in range(n):
            step(1)
        return (time.thread_time() - t0) / n

    def with_law():
        s = phdlab.Session("rod_chirp", set=one_case)
        s.set_law(0, lambda dq, dqd, t: 20.0 * dq + 0.4 * dqd)
        return s

    # Interleaved, best of 5: the machine's load only ever adds time.
    bulk, single, law = [], [], []
    for _ in range(5):
        bulk.append(per_tick_bulk(phdlab.Session("rod_chirp", set=one_case)))
        single.append(per_tick_single(phdlab.Session("rod_chirp", set=one_case)))
        law.append(per_tick_bulk(with_law()))
    bulk, single, law = min(bulk), min(single), min(law)
    pd = lambda dq, dqd, t: 20.0 * dq + 0.4 * dqd
    python_call = min(timeit.repeat(lambda: pd(0.1, 0.2, 0.3), number=n, repeat=5, timer=time.thread_time)) / n
    print("Session.step on rod_chirp, one case (best of 5 x %d ticks, CPU time):" % n)
    print("  step(%d)              %.3f us per tick" % (n, bulk * 1e6))
    print("  step(1) per call        %.3f us  -> overhead %.3f us per call" % (single * 1e6, (single - bulk) * 1e6))
    print("  Python PD law           %.3f us per tick -> the law costs %.3f us per call" % (law * 1e6, (law - bulk) * 1e6))
    print("  (a bare Python call of the same lambda from Python: %.3f us)" % (python_call * 1e6))


if __name__ == "__main__":
    main()
