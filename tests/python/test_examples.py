# SPDX-License-Identifier: BSD-3-Clause
# The examples run headless (matplotlib's Agg backend) and produce their figures.
import os
import pathlib
import subprocess
import sys

from conftest import BUILD, ROOT

EXAMPLES = ROOT / "examples" / "python"


def run_example(name, *args):
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(BUILD / "python"))
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_zeta_over_inertia(tmp_path):
    out = run_example("zeta_over_inertia.py", "--quick", "--out", tmp_path / "zeta.png")
    assert (tmp_path / "zeta.png").stat().st_size > 10000
    assert "phd" in out and "pd" in out


def test_fit_eq13_to_a_log(tmp_path):
    out = run_example("fit_eq13_log.py", "--out", tmp_path / "bode.png", "--workdir", tmp_path)
    assert (tmp_path / "bode.png").stat().st_size > 10000
    assert "zeta" in out
