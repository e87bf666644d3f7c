# SPDX-License-Identifier: BSD-3-Clause
# `cmake --install` puts the package into site-packages (here under a scratch prefix); it imports
# from there and finds the shipped experiments.
import glob
import os
import subprocess
import sys

from conftest import BUILD


def test_cmake_install_gives_an_importable_package(tmp_path):
    prefix = tmp_path / "prefix"
    p = subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(prefix), "--component", "python"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    inits = glob.glob(str(prefix / "lib" / "python3*" / "*-packages" / "phdlab" / "__init__.py"))
    assert len(inits) == 1, os.listdir(prefix)
    site = os.path.dirname(os.path.dirname(inits[0]))
    code = "import phdlab; print(phdlab.__file__); print(len(phdlab.list_experiments()))"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = site
    q = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert q.returncode == 0, q.stderr
    where, count = q.stdout.split()
    assert where.startswith(site) and int(count) >= 6
