# SPDX-License-Identifier: BSD-3-Clause
# phdlab.sweep / phdlab.collect: the command line's sweep through Python, same results.csv.
import csv
import io

import pytest

import phdlab

# Three rod points (10 s each, one tip mass); k = 1e9 diverges, so that point is recorded as failed.
SWEEP = """kind = "sweep"
base = "rod_chirp"
[set.sim]
duration_s = 10.0
[set.robot]
tip_masses_kg = [0.66]
[set.controller.pd]
b = 0.4
[[axis]]
key = "controller.phd.k"
values = [15.0, 1e9, 30.0]
"""


@pytest.fixture
def sweep_file(tmp_path):
    path = tmp_path / "small_sweep.toml"
    path.write_text(SWEEP)
    return path


def test_sweep_table_equals_the_command_lines_results(cli, sweep_file, tmp_path):
    r = phdlab.sweep(sweep_file, out=tmp_path / "py", jobs=2)
    assert (r.selected, r.ran, r.skipped, r.failed) == (3, 3, 0, 1)
    p = cli("sweep", "run", sweep_file, "--out", tmp_path / "cli", "--jobs", "1", "--quiet")
    assert p.returncode == 3, p.stderr  # a failed point: exit status says so
    assert (tmp_path / "py" / "results.csv").read_bytes() == (tmp_path / "cli" / "results.csv").read_bytes()

    rows = list(csv.DictReader(io.StringIO((tmp_path / "cli" / "results.csv").read_text())))
    table = r.table
    statuses = list(table["status"])
    assert statuses == [row["status"] for row in rows]
    assert statuses.count("failed") == 1
    zeta = [float(z) for z, s in zip(table["zeta_frf"], statuses) if s == "ok"]
    assert zeta == [float(row["zeta_frf"]) for row in rows if row["status"] == "ok"]


def test_sweep_resumes_and_collect_reads_a_folder(sweep_file, tmp_path):
    out = tmp_path / "s"
    first = phdlab.sweep(sweep_file, out=out, jobs=1)
    again = phdlab.sweep(sweep_file, out=out, jobs=1)
    assert (again.ran, again.skipped, again.failed) == (0, 3, 1)
    rerun = phdlab.sweep(sweep_file, out=out, jobs=1, rerun_failed=True)
    assert (rerun.ran, rerun.failed) == (1, 1)
    collected = phdlab.collect(out)
    assert list(collected["status"]) == list(first.table["status"])


def test_bad_sweep_input_raises_input_error_and_writes_nothing(sweep_file, tmp_path):
    sweep_file.write_text(SWEEP.replace("controller.phd.k", "controller.phd.kk"))
    out = tmp_path / "bad"
    with pytest.raises(phdlab.InputError, match="controller.phd.kk"):
        phdlab.sweep(sweep_file, out=out)
    assert not out.exists()
    with pytest.raises(phdlab.InputError):
        phdlab.collect(tmp_path)  # no manifest.csv: not a sweep folder
