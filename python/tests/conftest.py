"""Shared fixtures: the blowout CLI and the source tree (set by ctest, else guessed)."""
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("BLOWOUT_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
EXE = os.environ.get("BLOWOUT_EXE", os.path.join(SOURCE_DIR, "build", "blowout"))


def cli(*args, cwd=None):
    """Runs the blowout CLI; returns (exit code, stdout, stderr)."""
    p = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def cli_error(*args):
    """The CLI's one-line message for bad input (exit code 2), without 'blowout: error: '."""
    code, out, err = cli(*args)
    assert code == 2, (code, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    prefix = "blowout: error: "
    assert lines[0].startswith(prefix), err
    return lines[0][len(prefix):]


@pytest.fixture
def source_dir():
    return SOURCE_DIR


def paper_files():
    d = os.path.join(SOURCE_DIR, "scenarios", "paper")
    return sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".toml"))
