"""The installed package: the compiled core is present, versions agree, the CLI answers."""

import re
import subprocess
import sys
from pathlib import Path

import tomllib

import cplace

ROOT = Path(__file__).resolve().parents[2]


def test_compiled_core_is_importable():
    # An empty wheel (the SKBUILD pitfall) would fail here.
    import cplace._core as core

    assert Path(core.__file__).suffix == ".so"
    assert core.CameraIntrinsics is cplace.CameraIntrinsics


def test_versions_agree_with_pyproject():
    with open(ROOT / "pyproject.toml", "rb") as stream:
        expected = tomllib.load(stream)["project"]["version"]
    assert cplace.__version__ == expected
    assert cplace._core.__version__ == expected
    assert cplace.build_info()["version"] == expected


def test_build_info_lists_design_card_libraries():
    libraries = {lib["name"]: lib["version"] for lib in cplace.build_info()["libraries"]}
    for name in ("Eigen", "PCL", "OctoMap", "FCL", "OMPL", "Bullet"):
        assert re.fullmatch(r"\d+\.\d+(\.\d+)?", libraries[name]), (name, libraries.get(name))


def test_public_names_are_exported_explicitly():
    for name in cplace.__all__:
        assert hasattr(cplace, name), name


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "cplace", *args], capture_output=True, text=True, check=False
    )


def test_cli_version_and_help():
    version = _cli("--version")
    assert version.returncode == 0
    assert version.stdout.strip() == f"cplace {cplace.__version__}"
    help_text = _cli("--help")
    assert help_text.returncode == 0
    assert "demo" in help_text.stdout and "info" in help_text.stdout


def test_cli_info_prints_real_library_versions():
    info = _cli("info")
    assert info.returncode == 0, info.stderr
    for lib in cplace.build_info()["libraries"]:
        assert lib["name"] in info.stdout and lib["version"] in info.stdout


def test_cli_rejects_unknown_command():
    result = _cli("no-such-command")
    assert result.returncode == 2
    assert "invalid choice" in result.stderr


def test_the_stub_declares_every_name_exported_from_the_core():
    import ast

    stub = ast.parse((Path(cplace.__file__).parent / "_core.pyi").read_text())
    declared = {node.name for node in stub.body if isinstance(node, ast.ClassDef | ast.FunctionDef)}
    from_core = [n for n in cplace.__all__ if n != "__version__" and hasattr(cplace._core, n)]
    missing = sorted(set(from_core) - declared)
    assert not missing, f"_core.pyi lacks {missing}"


def test_the_stub_is_generated_from_the_compiled_module(tmp_path):
    """The committed stub is pybind11-stubgen's output for the module as built: a signature that
    changes without `make stubs` fails here."""
    tools = Path(__file__).resolve().parents[2] / "tools"
    fresh = tmp_path / "_core.pyi"
    subprocess.run([sys.executable, str(tools / "generate_stubs.py"), str(fresh)], check=True)
    committed = (Path(cplace.__file__).parent / "_core.pyi").read_text()
    assert fresh.read_text() == committed, "python/cplace/_core.pyi is stale: run `make stubs`"
