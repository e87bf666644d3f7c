# SPDX-License-Identifier: BSD-3-Clause
# Ctrl-C: KeyboardInterrupt stops a run or a session between two ticks and leaves nothing half-written;
# the module works normally afterwards.
import _thread
import os
import signal
import threading
import time

import pytest

import phdlab

LONG = {"sim.duration_s": 600.0, "cases.controllers": ["phd"], "robot.tip_masses_kg": [0.66]}


@pytest.fixture(autouse=True)
def python_handles_sigint():
    # A process started in the background by a non-interactive shell inherits SIGINT ignored; Python then
    # installs no KeyboardInterrupt handler and interrupt_main() does nothing. Install it for these tests.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def interrupt_after(seconds, how):
    t = threading.Timer(seconds, how)
    t.start()
    return t


@pytest.mark.parametrize("how", [_thread.interrupt_main, lambda: os.kill(os.getpid(), signal.SIGINT)],
                         ids=["interrupt_main", "SIGINT"])
def test_keyboard_interrupt_stops_a_run_and_writes_nothing(tmp_path, how):
    t0 = time.monotonic()
    timer = interrupt_after(0.5, how)
    with pytest.raises(KeyboardInterrupt):
        phdlab.run("rod_chirp", set=LONG, out=tmp_path / "out", jobs=1)
    timer.join()
    assert time.monotonic() - t0 < 10.0  # 600 s of simulation take far longer
    assert os.listdir(tmp_path) == []  # no output, no partial folder, no lock file
    # The module runs again normally (the stop request was cleared).
    r = phdlab.run("rod_chirp", set={"sim.duration_s": 3.0}, out=tmp_path / "again", figures=False)
    assert os.path.isfile(os.path.join(r.out, "summary.json"))


def test_keyboard_interrupt_stops_a_session_step():
    s = phdlab.Session("rod_chirp", set=LONG)
    timer = interrupt_after(0.3, _thread.interrupt_main)
    with pytest.raises(KeyboardInterrupt):
        s.step(s.total_ticks)
    timer.join()
    assert 0 < s.tick < s.total_ticks
    tick = s.tick
    s.step(10)
    assert s.tick == tick + 10


def test_keyboard_interrupt_in_a_python_law():
    s = phdlab.Session("rod_chirp", set=LONG)
    s.set_law(0, lambda dq, dqd, t: 20.0 * dq - 0.4 * dqd)
    timer = interrupt_after(0.3, _thread.interrupt_main)
    with pytest.raises(KeyboardInterrupt):
        s.step(s.total_ticks)
    timer.join()
    assert 0 < s.tick < s.total_ticks
