"""The Python API reference with pdoc: the package's docstrings and the compiled module's
signatures, as HTML in OUT (default build/docs/python). Any warning (an annotation pdoc cannot
resolve, a broken cross-reference) fails the build.

    .venv/bin/python tools/build_python_docs.py [OUT]
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

SUBMODULES = ("pipeline", "sim", "bench", "objects", "progress", "config", "urdf")


def build(out: Path) -> Path:
    import pdoc
    import pdoc.render

    warnings.simplefilter("error")
    pdoc.render.configure(docformat="markdown", show_source=False, search=True)
    # The package's __all__ lists its names, not its submodules: pdoc is given them.
    pdoc.pdoc("cplace", *(f"cplace.{m}" for m in SUBMODULES), output_directory=out)
    return out / "cplace.html"


if __name__ == "__main__":
    index = build(Path(sys.argv[1] if len(sys.argv) > 1 else "build/docs/python"))
    print(f"python reference: {index}")
