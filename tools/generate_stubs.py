"""Writes the typing stub of the compiled module `cplace._core` (pybind11-stubgen) to a path.

`make stubs` runs it into python/cplace/_core.pyi; tests/python/test_package.py runs it into a
temporary folder and checks that the committed stub is the same, so that no signature can drift
from its stub.
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def generate(destination: Path) -> None:
    with tempfile.TemporaryDirectory() as scratch:
        subprocess.run(
            [
                sys.executable, "-m", "pybind11_stubgen", "cplace._core", "--output-dir", scratch,
                # Default values whose repr is no Python expression (an Environment, a params
                # object) are written as `...`.
                "--ignore-invalid-expressions", ".*",
                "--numpy-array-use-type-var",
            ],
            check=True,
            capture_output=True,
            text=True,
        )  # fmt: skip
        shutil.copyfile(Path(scratch) / "cplace" / "_core.pyi", destination)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: generate_stubs.py DESTINATION.pyi")
    generate(Path(sys.argv[1]))
