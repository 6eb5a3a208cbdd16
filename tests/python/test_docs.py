"""`make docs`: the C++ reference (Doxygen) and the Python one (pdoc) build without a warning, and
every public C++ class and every name of `cplace.__all__` has an entry."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import cplace

ROOT = Path(__file__).resolve().parents[2]


def public_classes() -> set[str]:
    """The classes and structs the public headers define in namespace cplace (not in detail,
    not nested, not forward declarations)."""
    names = set()
    for header in (ROOT / "cpp" / "include" / "cplace").glob("*.h"):
        text = re.sub(r"//[^\n]*", "", header.read_text(encoding="utf-8"))
        for match in re.finditer(r"^(?:class|struct)\s+(\w+)(?:\s+final)?\s*[:{]", text, re.M):
            names.add(f"cplace::{match.group(1)}")
    return names


def test_the_cpp_reference_builds_without_warnings_and_lists_every_public_class(tmp_path):
    assert shutil.which("doxygen"), "doxygen is installed by tools/install-system-deps.sh"
    config = (ROOT / "docs" / "Doxyfile").read_text() + f"\nOUTPUT_DIRECTORY = {tmp_path}\n"
    run = subprocess.run(
        ["doxygen", "-"], input=config, cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert run.returncode == 0 and not run.stderr.strip(), run.stderr
    index = ET.parse(tmp_path / "xml" / "index.xml").getroot()
    documented = {
        c.findtext("name") for c in index.iter("compound") if c.get("kind") in ("class", "struct")
    }
    expected = public_classes()
    assert len(expected) > 40
    assert expected <= documented, sorted(expected - documented)
    assert not any("detail" in name for name in documented)
    assert (tmp_path / "html" / "index.html").stat().st_size > 1000


def test_the_python_reference_builds_without_warnings_and_has_every_public_name(tmp_path):
    run = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "build_python_docs.py"), str(tmp_path)],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    page = (tmp_path / "cplace.html").read_text(encoding="utf-8")
    missing = [name for name in cplace.__all__ if f'id="{name}"' not in page]
    assert not missing, missing
    for module in ("pipeline", "sim", "bench", "progress"):
        assert (tmp_path / "cplace" / f"{module}.html").exists(), module
