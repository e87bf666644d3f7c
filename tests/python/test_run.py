# SPDX-License-Identifier: BSD-3-Clause
# phdlab.run against the command line: the same summary bit for bit, the same files, and the in-memory
# tables equal to the CSV files, as views of the C++ results (no copy per sample).
import filecmp
import json
import os

import numpy as np
import pytest

import phdlab


def test_list_experiments_and_keys():
    names = [e["name"] for e in phdlab.list_experiments()]
    assert "rod_chirp" in names and "draco_stand" in names
    keys = {k["key"]: k for k in phdlab.keys("rod_chirp")}
    beta = keys["controller.<name>.beta"]
    assert beta["type"] == "number" and beta["kind"] == "rod"
    assert keys["sim.dt_s"]["unit"] == "s"
    assert keys["output.timeseries"]["default"] is True
    assert {k["kind"] for k in phdlab.keys("draco_stand")} == {"draco"}


def test_keys_match_the_command_line(cli):
    p = cli("keys", "rod_step")
    assert p.returncode == 0
    rows = [line.split()[0] for line in p.stdout.splitlines()[2:] if line.strip() and not line.startswith(" ")]
    assert rows == [k["key"] for k in phdlab.keys("rod_step")]


@pytest.mark.parametrize("jobs", [1, 2])
def test_summary_equals_command_line_bit_for_bit(cli_rod_chirp, jobs):
    r = phdlab.run("rod_chirp", jobs=jobs)
    expected = (cli_rod_chirp / "summary.json").read_text()
    assert r.summary_json == expected
    assert r.summary == json.loads(expected)
    assert r.out is None
    assert [c.name for c in r.cases] == [c["name"] for c in r.summary["cases"]]


def test_written_folder_equals_command_line(cli_rod_chirp, tmp_path):
    r = phdlab.run("rod_chirp", out=tmp_path / "py", figures=False)
    assert r.out == str(tmp_path / "py")
    cmp = filecmp.dircmp(cli_rod_chirp, tmp_path / "py")

    def same(c):
        assert not c.left_only and not c.right_only, (c.left_only, c.right_only)
        _, mismatch, errors = filecmp.cmpfiles(c.left, c.right, c.common_files, shallow=False)
        assert not mismatch and not errors, (c.left, mismatch, errors)
        for sub in c.subdirs.values():
            same(sub)

    same(cmp)


def test_tables_equal_the_csv_files_without_copies(cli_rod_chirp):
    r = phdlab.run("rod_chirp")
    case = r["phd_m0.66kg"]
    csv = np.loadtxt(cli_rod_chirp / "phd_m0.66kg" / "timeseries.csv", delimiter=",", skiprows=1)
    header = (cli_rod_chirp / "phd_m0.66kg" / "timeseries.csv").open().readline().strip().split(",")
    assert list(case.timeseries) == header
    for j, name in enumerate(header):
        col = case.timeseries[name]
        np.testing.assert_array_equal(col, csv[:, j])
        assert not col.flags.owndata and col.base is not None  # a view of the C++ vector
    frf = np.loadtxt(cli_rod_chirp / "phd_m0.66kg" / "frf.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(case.frf["f_hz"], frf[:, 0])
    np.testing.assert_allclose(np.abs(case.frf["h"]), frf[:, 1], rtol=1e-15, atol=0)
    np.testing.assert_allclose(np.abs(case.frf["fit"]), frf[:, 4], rtol=1e-15, atol=0)
    cycles = np.loadtxt(cli_rod_chirp / "phd_m0.66kg" / "cycles.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(case.cycles["zeta"], cycles[:, 3])
    loops = np.loadtxt(cli_rod_chirp / "phd_m0.66kg" / "loops.csv", delimiter=",", skiprows=1)
    assert [l["band"] for l in case.loops] == [l["band"] for l in case.summary["loops"]]
    np.testing.assert_array_equal(np.concatenate([l["tau_controller_Nm"] for l in case.loops]), loops[:, 4])
    assert case.timeseries_frame().shape == csv.shape


def test_seed_and_set_as_the_command_line(cli, tmp_path):
    args = {"sim.duration_s": 5.0, "sensor.q_noise_rad": 1e-4, "cases.controllers": ["phd"],
            "robot.tip_masses_kg": [0.66], "controller.phd.beta": 0.25}
    r = phdlab.run("rod_step", set=args, seed=7)
    sets = sum((["--set", "%s=%s" % (k, phdlab._toml(v, k))] for k, v in args.items()), [])
    p = cli("run", "rod_step", *sets, "--seed", "7", "--quiet", "--no-figures", "--out", tmp_path / "c")
    assert p.returncode == 0, p.stderr
    assert r.summary_json == (tmp_path / "c" / "summary.json").read_text()
    assert r.summary["seed"] == 7


def test_draco_run_in_memory():
    r = phdlab.run("draco_stand", set={"sim.duration_s": 0.2})
    assert r.summary["kind"] == "draco" and r.out is None


def test_draco_timeseries_equal_the_csv_files(cli, tmp_path):
    import numpy as np
    sets = {"sim.duration_s": 0.5, "output.decimate": 5}
    r = phdlab.run("draco_stand", set=sets, jobs=2)
    p = cli("run", "draco_stand", "--quiet", "--no-figures", "--jobs", "1", "--out", tmp_path / "c",
            "--set", "sim.duration_s=0.5", "--set", "output.decimate=5")
    assert p.returncode == 0, p.stderr
    assert [c.name for c in r.cases] == [c["name"] for c in r.summary["cases"]]
    for case in r.cases:
        path = tmp_path / "c" / case.name / "timeseries.csv"
        header = path.open().readline().strip().split(",")
        csv = np.loadtxt(path, delimiter=",", skiprows=1)
        assert list(case.timeseries) == header
        assert len(case.timeseries[header[0]]) == csv.shape[0] >= 99  # 0.5 s at 1 kHz, every 5th tick
        for k, name in enumerate(header):
            np.testing.assert_array_equal(case.timeseries[name], csv[:, k])  # the CSV's shortest digits read back exactly


@pytest.mark.parametrize("experiment, sets", [("rod_chirp", {}), ("draco_stand", {"sim.duration_s": 0.5})])
def test_npy_timeseries_hold_the_csvs_numbers_bit_for_bit(cli, cli_rod_chirp, tmp_path, experiment, sets):
    import pandas as pd
    args = sum((["--set", "%s=%s" % (k, phdlab._toml(v, k))] for k, v in sets.items()), [])
    if experiment == "rod_chirp":
        csv_dir = cli_rod_chirp
    else:
        csv_dir = tmp_path / "csv"
        p = cli("run", experiment, *args, "--quiet", "--no-figures", "--out", csv_dir)
        assert p.returncode == 0, p.stderr
    r = phdlab.run(experiment, set={**sets, "output.timeseries_format": "npy"}, out=tmp_path / "npy", figures=False)
    for case in r.cases:
        folder = tmp_path / "npy" / case.name
        assert not (folder / "timeseries.csv").exists()
        a = np.load(folder / "timeseries.npy")  # a structured array: one float64 field per CSV column
        csv = pd.read_csv(csv_dir / case.name / "timeseries.csv", float_precision="round_trip")
        assert list(a.dtype.names) == list(csv.columns) == list(case.timeseries)
        assert all(a.dtype[name] == np.dtype("<f8") for name in a.dtype.names)
        frame = pd.DataFrame(a)
        assert frame.shape == csv.shape
        assert (frame.to_numpy().view(np.uint64) == csv.to_numpy().view(np.uint64)).all()  # same bits, -0 and NaN too
        np.testing.assert_array_equal(a[a.dtype.names[1]], case.timeseries[a.dtype.names[1]])
        from_npy, from_csv = phdlab.load_timeseries(folder), phdlab.load_timeseries(csv_dir / case.name)
        assert list(from_npy) == list(from_csv) == list(case.timeseries)
        for name in from_npy:
            assert (from_npy[name].view(np.uint64) == from_csv[name].view(np.uint64)).all(), name
    # The folder's summary is the CSV run's: the format changes the file, not the numbers.
    def without_wall_clock(summary):
        for c in summary["cases"]:
            c.get("qp", {}).pop("solve_time_wall_clock_us", None)  # DRACO's QP timing: the machine's, not the run's
        return summary
    assert without_wall_clock(r.summary) == without_wall_clock(json.loads((csv_dir / "summary.json").read_text()))


def test_load_timeseries_bad_input(tmp_path):
    with pytest.raises(phdlab.InputError, match="no timeseries.npy or timeseries.csv"):
        phdlab.load_timeseries(tmp_path)
    with pytest.raises(phdlab.InputError, match="no such file"):
        phdlab.load_timeseries(tmp_path / "none.npy")
    np.save(tmp_path / "plain.npy", np.zeros((3, 2)))
    with pytest.raises(phdlab.InputError, match="structured array"):
        phdlab.load_timeseries(tmp_path / "plain.npy")
    (tmp_path / "ragged.csv").write_text("t_s,q_rad\n0,1\n0.001\n")
    with pytest.raises(phdlab.InputError, match="line 3: 1 fields, the header has 2"):
        phdlab.load_timeseries(tmp_path / "ragged.csv")
    (tmp_path / "frf.csv").write_text("f_hz,h\n0.1,2\n")
    with pytest.raises(phdlab.InputError, match="expected 't_s'"):
        phdlab.load_timeseries(tmp_path / "frf.csv")
    (tmp_path / "summary.json").write_text("{}")
    with pytest.raises(phdlab.InputError, match="expected a timeseries"):
        phdlab.load_timeseries(tmp_path / "summary.json")
    (tmp_path / "cut.npy").write_bytes((tmp_path / "plain.npy").read_bytes()[:-5])
    with pytest.raises(phdlab.InputError, match="cannot read as a time series"):
        phdlab.load_timeseries(tmp_path / "cut.npy")
    (tmp_path / "quoted.csv").write_text('t_s,"q_a,b"\n0,1\n')  # a joint named "a,b", as phdlab quotes it
    assert list(phdlab.load_timeseries(tmp_path / "quoted.csv")) == ["t_s", "q_a,b"]
    (tmp_path / "case").mkdir()
    with pytest.raises(phdlab.InputError, match="it holds case folders: case"):
        phdlab.load_timeseries(tmp_path)
