"""Shared set-up of the Python package's tests: the command line they compare with, and one solver
thread so that runs in the test process and in the command line take the same arithmetic path."""

import json
import os
import pathlib
import subprocess

import pytest

os.environ.setdefault("RAYON_NUM_THREADS", "1")

ROOT = pathlib.Path(__file__).resolve().parents[2]


def binary() -> pathlib.Path:
    """The burstcoast command line: $BURSTCOAST_BIN, else the release build of this checkout."""
    path = pathlib.Path(os.environ.get("BURSTCOAST_BIN", ROOT / "target" / "release" / "burstcoast"))
    if not path.is_file():
        pytest.fail(f"{path}: no burstcoast binary; run `cargo build --release` first or set BURSTCOAST_BIN")
    return path


class Cli:
    """Runs the command line from the repository root."""

    def __call__(self, *args, check=True):
        done = subprocess.run(
            [str(binary()), *map(str, args)], cwd=ROOT, capture_output=True, text=True
        )
        if check and done.returncode != 0:
            raise AssertionError(f"burstcoast {' '.join(map(str, args))} failed: {done.stderr}")
        return done

    def json(self, *args):
        return json.loads(self(*args).stdout)

    def error(self, *args):
        """The one-line message of a command that must fail (without the `error: ` prefix)."""
        done = self(*args, check=False)
        assert done.returncode != 0, f"burstcoast {' '.join(map(str, args))} succeeded"
        line = done.stderr.strip().splitlines()[-1]
        assert line.startswith("error: "), done.stderr
        return line[len("error: "):]


@pytest.fixture(scope="session")
def cli():
    return Cli()


@pytest.fixture(scope="session")
def root():
    return ROOT
