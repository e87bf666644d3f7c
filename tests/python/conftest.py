# SPDX-License-Identifier: BSD-3-Clause
# pytest set-up for the phdlab module: PHDLAB_BUILD (default: build/) gives the build tree whose
# python/ folder is imported and whose bin/phdlab is the command line the module is compared with.
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("PHDLAB_BUILD", ROOT / "build")).resolve()
sys.path.insert(0, str(BUILD / "python"))

import phdlab  # noqa: E402


@pytest.fixture(scope="session")
def cli():
    """Runs the command line: cli("run", "rod_chirp", ...) -> CompletedProcess (text)."""
    exe = BUILD / "bin" / "phdlab"
    if not exe.exists():
        pytest.fail("%s is missing: build the phdlab target first" % exe)

    def call(*args, cwd=None):
        return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, cwd=cwd)

    return call


@pytest.fixture(scope="session")
def cli_rod_chirp(cli, tmp_path_factory):
    """`phdlab run rod_chirp` once for the session: its output folder."""
    out = tmp_path_factory.mktemp("cli") / "rod_chirp"
    p = cli("run", "rod_chirp", "--jobs", "2", "--quiet", "--no-figures", "--out", out)
    assert p.returncode == 0, p.stderr
    return out


def cli_error(cli, *args):
    """The one-line message the command line gives for bad input (exit status 2), without its prefix."""
    p = cli(*args)
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    prefix = "phdlab: error: "
    assert lines[0].startswith(prefix), lines[0]
    return lines[0][len(prefix):]
