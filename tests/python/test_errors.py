# SPDX-License-Identifier: BSD-3-Clause
# Errors: InputError (a ValueError) and SimulationError (a RuntimeError) with the command line's one-line
# messages; nothing written by a refused or failed run.
import os

import pytest

import phdlab
from conftest import cli_error


def test_error_kinds():
    assert issubclass(phdlab.InputError, ValueError)
    assert issubclass(phdlab.SimulationError, RuntimeError)


@pytest.mark.parametrize("key,value,cli_value", [
    ("controller.phd.bta", 0.3, "0.3"),              # no such key
    ("controller.phd.beta", 1.5, "1.5"),             # out of range
    ("sim.engine", "warp", "warp"),                  # not one of the choices
    ("robot.tip_masses_kg", [], "[]"),               # an empty array
    ("sim.dt_s", "fast", "fast"),                    # a string for a number
])
def test_bad_keys_give_the_command_lines_message(cli, tmp_path, key, value, cli_value):
    expected = cli_error(cli, "run", "rod_chirp", "--quiet", "--set", "%s=%s" % (key, cli_value))
    with pytest.raises(phdlab.InputError) as e:
        phdlab.run("rod_chirp", set={key: value}, out=tmp_path / "out")
    assert str(e.value) == expected
    assert os.listdir(tmp_path) == []
    with pytest.raises(phdlab.InputError) as e:
        phdlab.Session("rod_chirp", set={key: value})
    assert str(e.value) == expected


def test_unknown_experiment(cli):
    expected = cli_error(cli, "run", "no_such_experiment")
    with pytest.raises(phdlab.InputError) as e:
        phdlab.run("no_such_experiment")
    assert str(e.value) == expected
    with pytest.raises(ValueError):
        phdlab.keys("no_such_experiment")


def test_session_set_refuses_bad_keys_and_fixed_keys():
    s = phdlab.Session("rod_chirp", set={"sim.duration_s": 3.0})
    with pytest.raises(phdlab.InputError, match="controller.phd.beta"):
        s.set("controller.phd.beta", 2.0)
    s.step(10)
    with pytest.raises(phdlab.InputError, match="cannot change while the session runs"):
        s.set("sim.dt_s", 0.002)
    with pytest.raises(phdlab.InputError, match="no such case"):
        s.sample(9)
    with pytest.raises(phdlab.InputError, match="no such channel|no channel"):
        s.value(0, "q_deg")
    assert s.tick == 10  # the refused changes left the session where it was


def test_simulation_error_gives_the_command_lines_message(cli, tmp_path):
    args = {"controller.phd.k": 1e8, "sim.duration_s": 3.0}
    p = cli("run", "rod_chirp", "--quiet", "--set", "controller.phd.k=1e8", "--set", "sim.duration_s=3",
            "--out", tmp_path / "cli")
    assert p.returncode == 3
    with pytest.raises(phdlab.SimulationError) as e:
        phdlab.run("rod_chirp", set=args, out=tmp_path / "py")
    assert "rod_joint" in str(e.value)
    assert p.stderr.strip().startswith("phdlab: simulation failed: " + str(e.value))
    assert os.listdir(tmp_path) == []


def test_bad_python_arguments():
    with pytest.raises(phdlab.InputError, match="seed"):
        phdlab.run("rod_chirp", seed=-1)
    with pytest.raises(phdlab.InputError, match="jobs"):
        phdlab.run("rod_chirp", jobs=0)
    with pytest.raises(phdlab.InputError, match="set"):
        phdlab.run("rod_chirp", set={"sim.dt_s": object()})
    # A pathlib.Path is taken as a path (relative: the current directory's, as --set's).
    import pathlib
    urdf = pathlib.Path(phdlab.data_dir()) / "assets" / "rod" / "rod.urdf"
    s = phdlab.Session("rod_chirp", set={"robot.urdf": urdf, "sim.duration_s": 5.0})
    assert len(s.cases) == 4 and 'urdf = "%s"' % urdf in s.resolved_toml
    with pytest.raises(phdlab.InputError, match="rod session"):
        phdlab.Session("draco_stand", set={"sim.duration_s": 0.1}).set_law(0, lambda dq, dqd, t: 0.0)
