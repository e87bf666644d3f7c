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


class Interrupter:
    """Calls `how` (a Ctrl-C) every 20 ms from 50 ms on, until the first one raises KeyboardInterrupt.

    One timed Ctrl-C raced the work: a 600 s session steps in about 0.3 s here, so a Ctrl-C at 0.3 s could
    come after it had finished (DID NOT RAISE) and then interrupt pytest itself. Repeating it makes the test
    independent of the machine's speed. Within the with-block SIGINT's handler raises KeyboardInterrupt as
    Python's own does, but only once: a Ctrl-C sent while the first was being raised is absorbed. (The
    handler is installed here also because a process started in the background by a non-interactive shell
    inherits SIGINT ignored, and then Python installs none and interrupt_main() does nothing.)
    """

    def __init__(self, how):
        self.how = how
        self.raised = threading.Event()
        self.thread = threading.Thread(target=self._loop, daemon=True)

    def _handler(self, signum, frame):
        if not self.raised.is_set():
            self.raised.set()
            raise KeyboardInterrupt

    def _loop(self):
        if self.raised.wait(0.05):
            return
        while True:
            self.how()
            if self.raised.wait(0.02):
                return

    def __enter__(self):
        self.previous = signal.signal(signal.SIGINT, self._handler)
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.raised.set()
        self.thread.join()
        time.sleep(0.01)  # the main thread runs a Ctrl-C still pending (absorbed) before the handler goes
        signal.signal(signal.SIGINT, self.previous)
        return False


@pytest.mark.parametrize("how", [_thread.interrupt_main, lambda: os.kill(os.getpid(), signal.SIGINT)],
                         ids=["interrupt_main", "SIGINT"])
def test_keyboard_interrupt_stops_a_run_and_writes_nothing(tmp_path, how):
    t0 = time.monotonic()
    with Interrupter(how), pytest.raises(KeyboardInterrupt):
        phdlab.run("rod_chirp", set=LONG, out=tmp_path / "out", jobs=1)
    assert time.monotonic() - t0 < 10.0  # 600 s of simulation take far longer
    assert os.listdir(tmp_path) == []  # no output, no partial folder, no lock file
    # The module runs again normally (the stop request was cleared).
    r = phdlab.run("rod_chirp", set={"sim.duration_s": 3.0}, out=tmp_path / "again", figures=False)
    assert os.path.isfile(os.path.join(r.out, "summary.json"))


def test_keyboard_interrupt_stops_a_session_step():
    s = phdlab.Session("rod_chirp", set=LONG)
    with Interrupter(_thread.interrupt_main), pytest.raises(KeyboardInterrupt):
        s.step(s.total_ticks)
    assert 0 < s.tick < s.total_ticks
    tick = s.tick
    s.step(10)
    assert s.tick == tick + 10


def test_keyboard_interrupt_in_a_python_law():
    s = phdlab.Session("rod_chirp", set=LONG)
    s.set_law(0, lambda dq, dqd, t: 20.0 * dq - 0.4 * dqd)
    with Interrupter(_thread.interrupt_main), pytest.raises(KeyboardInterrupt):
        s.step(s.total_ticks)
    assert 0 < s.tick < s.total_ticks
