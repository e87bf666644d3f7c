# SPDX-License-Identifier: BSD-3-Clause
"""PHD Lab from Python: experiments, sessions, impedance laws and analysis, with the command line's numbers.

    import phdlab
    r = phdlab.run("rod_chirp", set={"controller.phd.beta": 0.2})
    r.summary["cases"][0]["zeta_frf"]          # summary.json as dicts
    r.cases[0].timeseries["q_rad"]             # numpy arrays, one value per recorded tick

    s = phdlab.Session("rod_chirp")
    s.set_law(0, lambda dq, dqd, t: 20.0 * dq + 1.5 * dqd)   # a law of your own on case 0
    s.step(1000)
    s.sample(0)["q_rad"]

Errors: InputError (a ValueError) for bad input and SimulationError (a RuntimeError) when a simulation
diverges, each with the command line's one-line message. Ctrl-C stops a run (KeyboardInterrupt) and leaves
no output folder behind. C++ runs with the GIL released.
"""

import json as _json
import math as _math
import os as _os

from . import _core
from ._core import InputError, SimulationError
from . import analysis, laws

InputError.__module__ = SimulationError.__module__ = __name__  # shown as phdlab.InputError

__all__ = ["InputError", "SimulationError", "list_experiments", "keys", "run", "RunResult", "CaseResult", "Session",
           "sweep", "collect", "SweepResult", "laws", "analysis", "data_dir", "load_timeseries"]


def data_dir():
    """The folder holding the shipped experiments/ and assets/ ($PHDLAB_DATA_DIR, else the source tree)."""
    return _core.data_dir()


def list_experiments():
    """The shipped experiments: a list of {"name", "description", "path"}, sorted by name."""
    return _core.list_experiments()


def keys(name_or_path):
    """The key table of an experiment's kind (as `phdlab keys EXPERIMENT`): one dict per key with
    key, type, default (None when required or computed), default_text, range, min, max, choices, unit,
    description and kind."""
    return _core.keys(str(name_or_path))


def _toml(value, key):
    """A Python value as the TOML text --set takes: numbers, bools, strings, lists of these."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if _math.isnan(value):
            return "nan"
        if _math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _json.dumps(value)  # a TOML basic string
    if hasattr(value, "__fspath__"):  # pathlib.Path: a path key (robot.urdf, render.font)
        return _toml(_os.fspath(value), key)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v, key) for v in value) + "]"
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return _toml(value.tolist(), key)
    raise InputError("set: key '%s': expected a number, bool, string, path or list, got %s" % (key, type(value).__name__))


def _overrides(set):
    if set is None:
        return []
    if not isinstance(set, dict):
        raise InputError("set: expected a dict {dotted.key: value}, got %s" % type(set).__name__)
    return ["%s=%s" % (k, _toml(v, k)) for k, v in set.items()]


def _seed(seed):
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError("seed: expected an integer >= 0, got %r" % (seed,))
    return seed


class CaseResult:
    """One case of a run, its tables as numpy arrays (views of the C++ results, no copies):

    timeseries  {channel: array}: the timeseries.csv columns at every recorded tick ("t_s", "q_rad", ...);
                empty when the file sets output.timeseries = false
    frf         chirp runs: {"f_hz", "h" (complex, rad per N m), "fit" (the eq. 13 model, complex)}
    cycles      chirp runs: {"f_hz", "energy_J", "amplitude_rad", "zeta"} per chirp cycle (cycles.csv)
    loops       chirp runs: one dict per single loop (as summary "loops" with "t_s", "dq_rad",
                "tau_controller_Nm" arrays), sorted by frequency
    summary     this case's entry of summary["cases"]
    """

    def __init__(self, name, tables, summary):
        self.name = name
        self.summary = summary
        self.timeseries = dict(tables.get("timeseries", {}))
        self.frf = None
        self.cycles = dict(tables.get("cycles", {}))
        self.loops = []
        frf = tables.get("frf")
        if frf is not None:
            self.frf = {"f_hz": frf["f_hz"], "h": frf["h_re_rad_per_Nm"] + 1j * frf["h_im_rad_per_Nm"],
                        "fit": frf["fit_re_rad_per_Nm"] + 1j * frf["fit_im_rad_per_Nm"]}
        loops = tables.get("loops")
        if loops is not None and len(loops["band"]):
            import numpy as np
            band = loops["band"]
            edges = np.flatnonzero(np.diff(band)) + 1
            starts = np.concatenate(([0], edges))
            ends = np.concatenate((edges, [len(band)]))
            described = (summary or {}).get("loops", [])
            for i, (b, e) in enumerate(zip(starts, ends)):
                loop = dict(described[i]) if i < len(described) else {"index": i}
                loop.update(t_s=loops["t_s"][b:e], dq_rad=loops["dq_rad"][b:e],
                            tau_controller_Nm=loops["tau_controller_Nm"][b:e])
                self.loops.append(loop)

    def timeseries_frame(self):
        """The time series as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd
        return pd.DataFrame(self.timeseries)

    def __repr__(self):
        return "CaseResult(%r, %d samples)" % (self.name, len(self.timeseries.get("t_s", ())))


class RunResult:
    """What phdlab.run returns: summary (summary.json as dicts), summary_json (its exact text), out (the
    output folder, or None when kept in memory) and cases (CaseResult per case, in case order; also by
    name through result["phd_m0.66kg"])."""

    def __init__(self, summary_json, out, tables):
        self.summary_json = summary_json
        self.summary = _json.loads(summary_json)
        self.out = out
        described = {c.get("name"): c for c in self.summary.get("cases", []) if isinstance(c, dict)}
        self.cases = [CaseResult(name, t, described.get(name)) for name, t in tables]

    def __getitem__(self, name):
        for c in self.cases:
            if c.name == name:
                return c
        raise KeyError("no case %r (cases: %s)" % (name, ", ".join(c.name for c in self.cases)))

    def __repr__(self):
        return "RunResult(%r, cases=%s, out=%r)" % (self.summary.get("experiment"), [c.name for c in self.cases], self.out)


def run(name_or_path, set=None, seed=None, jobs=None, out=None, figures=True, progress=False):
    """Runs an experiment as `phdlab run` does and returns a RunResult.

    name_or_path  a shipped experiment ("rod_chirp") or a path to a TOML file
    set           {dotted.key: value} overrides, as --set key=value
    seed          overrides the file's seed (--seed)
    jobs          cases run on this many threads (None: one per core); the numbers do not depend on it
    out           None: results kept in memory only; a folder path: also written there as `phdlab run --out`
                  writes it (figures unless figures=False)
    progress      the command line's progress line on stderr for runs over a second

    The summary is that of the command line bit for bit. Ctrl-C raises KeyboardInterrupt and leaves no
    folder at `out`.
    """
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise InputError("jobs: expected an integer >= 1, got %r" % (jobs,))
    summary_json, out_dir, tables = _core.run(str(name_or_path), _overrides(set), _seed(seed), jobs or 0,
                                              None if out is None else str(out), bool(figures), bool(progress))
    return RunResult(summary_json, out_dir, tables)


def _table(columns):
    """A sweep's {column: list} as a pandas DataFrame when pandas is installed, else {column: numpy array}
    (float64 for numeric columns with NaN for empty cells, object arrays for text)."""
    try:
        import pandas as pd
    except ImportError:
        pd = None
    if pd is not None:
        return pd.DataFrame(columns)
    import numpy as np
    out = {}
    for name, values in columns.items():
        if all(v is None or isinstance(v, (bool, float, int)) for v in values):
            out[name] = np.array([np.nan if v is None else float(v) for v in values], dtype=np.float64)
        else:
            out[name] = np.array(values, dtype=object)
    return out


class SweepResult:
    """What phdlab.sweep returns: out (the sweep folder), selected / ran / skipped / failed point counts,
    and table: results.csv (one row per point and case) as a pandas DataFrame, or a dict of numpy arrays
    without pandas."""

    def __init__(self, out, selected, ran, skipped, failed, columns):
        self.out, self.selected, self.ran, self.skipped, self.failed = out, selected, ran, skipped, failed
        self.table = _table(columns)

    def __repr__(self):
        return "SweepResult(out=%r, selected=%d, ran=%d, skipped=%d, failed=%d)" % (
            self.out, self.selected, self.ran, self.skipped, self.failed)


def sweep(name_or_path, out=None, jobs=None, rerun_failed=False, force=False):
    """Runs a sweep as `phdlab sweep run` does (resumable: points already complete in `out` are skipped)
    and returns a SweepResult whose table equals the folder's results.csv.

    name_or_path  a shipped sweep ("rod_inertia_sweep") or a path to a sweep file
    out           the sweep folder (None: sweeps/<name> under the working folder, as the command line)
    jobs          points at once (None: one per core); the numbers do not depend on it
    rerun_failed  run the failed points again; force: run every point again

    A failed point is a row with status "failed" and its message, not an exception; bad sweep input
    raises InputError before anything runs.
    """
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise InputError("jobs: expected an integer >= 1, got %r" % (jobs,))
    r = _core.sweep(str(name_or_path), None if out is None else str(out), jobs, bool(rerun_failed), bool(force))
    return SweepResult(*r)


def collect(out):
    """The results table of a sweep folder, complete or partial (as `phdlab sweep collect DIR`, which it
    also writes): a pandas DataFrame, or a dict of numpy arrays without pandas."""
    return _table(_core.collect(str(out)))


def load_timeseries(path):
    """A case's time series from an output folder: {channel: float64 array}, the same numbers whether the
    run wrote timeseries.npy (output.timeseries_format = "npy") or timeseries.csv. `path`: the file, or the
    case folder holding one (e.g. a sweep point's runs/3-<id>/phd_m0.66kg)."""
    import csv
    import numpy as np
    path = _os.fspath(path)
    if _os.path.isdir(path):
        found = [_os.path.join(path, n) for n in ("timeseries.npy", "timeseries.csv") if _os.path.isfile(_os.path.join(path, n))]
        if not found:
            cases = sorted(n for n in _os.listdir(path) if _os.path.isdir(_os.path.join(path, n)) and n != "figures")
            hint = (" (it holds case folders: %s)" % ", ".join(cases)) if cases else " (was output.timeseries false?)"
            raise InputError("%s: no timeseries.npy or timeseries.csv in this folder%s" % (path, hint))
        path = found[0]
    if not _os.path.exists(path):
        raise InputError("%s: no such file" % path)
    if not _os.path.isfile(path):
        raise InputError("%s: not a regular file" % path)
    if not path.endswith((".npy", ".csv")):
        raise InputError("%s: expected a timeseries.npy or timeseries.csv" % path)
    try:
        if path.endswith(".npy"):
            # phdlab's own files: a header over numpy's default 10 000 bytes (long joint names) is trusted.
            a = np.load(path, allow_pickle=False, max_header_size=1 << 24)
            if a.dtype.names is None:
                raise InputError("%s: expected a structured array (a field per channel), got dtype %s" % (path, a.dtype))
            table = {name: np.ascontiguousarray(a[name]) for name in a.dtype.names}
        else:
            with open(path, newline="", encoding="utf-8") as f:
                header = next(csv.reader(f), [])  # quoted names (a joint named "a,b") as written
                rows = list(csv.reader(f))
            bad = next((i for i, r in enumerate(rows) if len(r) != len(header)), None)
            if bad is not None:
                raise InputError("%s: line %d: %d fields, the header has %d" % (path, bad + 2, len(rows[bad]), len(header)))
            data = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
            table = {name: np.ascontiguousarray(data[:, j]) for j, name in enumerate(header)}
    except InputError:
        raise
    except (ValueError, OSError, EOFError, UnicodeDecodeError) as e:
        raise InputError("%s: cannot read as a time series: %s" % (path, e)) from None
    if not table or next(iter(table)) != "t_s":
        raise InputError("%s: not a time series (its first column is %r, expected 't_s')" % (path, next(iter(table), None)))
    return table


class Sample(dict):
    """The latest tick of one case: {channel: value}; .array is the same as a numpy array in channel order."""

    def __init__(self, channels, array):
        super().__init__(zip(channels, array.tolist()))
        self.array = array


class Session:
    """An experiment stepped tick by tick (experiments/session.h), every case in lockstep, with the
    numbers of `phdlab run` tick for tick.

        s = phdlab.Session("rod_chirp", set={"sim.duration_s": 10.0})
        s.step(100)                       # 100 ticks of every case
        s.set("controller.phd.beta", 0.2) # checked by the key table; applies from the next tick
        s.sample(0)["tau_controller_Nm"]  # the latest tick of case 0; s.samples(): [cases, channels]
        s.set_law(1, fn)                  # rod: fn(dq_rad, dqd_rad_s, t_s) -> torque_Nm on case 1
        s.snapshot("scene.png")           # the scene as it stands, drawn offscreen

    step() releases the GIL while the cases step; use a session from one thread at a time.
    """

    def __init__(self, name_or_path, set=None, seed=None):
        self._s = _core.Session(str(name_or_path), _overrides(set), _seed(seed))
        self.cases = list(self._s.case_names)
        self.channels = list(self._s.channels)

    kind = property(lambda self: self._s.kind, doc='"rod" or "draco"')
    dt_s = property(lambda self: self._s.dt_s, doc="the tick [s]")
    tick = property(lambda self: self._s.tick, doc="ticks done since the start (or reset())")
    time_s = property(lambda self: self._s.time_s, doc="simulated time of the latest sample [s]")
    total_ticks = property(lambda self: self._s.total_ticks, doc="the file's sim.duration_s in ticks")
    done = property(lambda self: self._s.done, doc="True once total_ticks are done (step() then does nothing)")
    resolved_toml = property(lambda self: self._s.resolved_toml,
                             doc="the experiment as a file `phdlab run` accepts, with every set() change")

    def _case(self, case):
        if isinstance(case, str):
            if case not in self.cases:
                raise InputError("case '%s': no such case (cases: %s)" % (case, ", ".join(self.cases)))
            return self.cases.index(case)
        return int(case)

    def step(self, n=1):
        """n ticks of every case (stops at the end of the run). Ctrl-C stops between two ticks."""
        self._s.step(int(n))
        return self

    def set(self, key, value):
        """Changes a key of the experiment file between two ticks (the key table checks it)."""
        self._s.set(str(key), _toml(value, key))

    def reset(self):
        """Back to t = 0 with the current parameters (and laws of your own)."""
        self._s.reset()

    def sample(self, case):
        """The latest tick of a case (index or name) as a Sample {channel: value}, .array in channel order."""
        return Sample(self.channels, self._s.sample(self._case(case)))

    def samples(self):
        """The latest tick of every case: a numpy array [cases, channels] (columns as self.channels)."""
        return self._s.samples()

    def value(self, case, channel):
        return self._s.value(self._case(case), str(channel))

    def set_law(self, case, fn):
        """Rod sessions: case (index or name) takes torque_Nm = fn(dq_rad, dqd_rad_s, t_s) in place of its
        law from the next tick, with dq = q_des - q_meas and dqd = -qd_meas as the built-in laws see them;
        None restores the file's law. The sample's tau_spring_Nm and tau_damping_Nm are then NaN. An
        exception in fn propagates out of step() with the tick unfinished."""
        self._s.set_law(self._case(case), fn)

    def snapshot(self, path, width=1280, height=720):
        """Draws the scene as it stands into a PNG (offscreen, OSMesa)."""
        self._s.snapshot(str(path), int(width), int(height))
        return str(path)

    def __repr__(self):
        return "Session(%s, cases=%s, t=%.3f s)" % (self.kind, self.cases, self.time_s)
