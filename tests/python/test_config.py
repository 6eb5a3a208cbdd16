"""Typed configuration loading."""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest

from cplace import config


@dataclass(frozen=True)
class Inner:
    resolution: float = 0.005
    mode: Literal["wide", "narrow"] = "wide"


@dataclass(frozen=True)
class Outer:
    seed: int = 0
    name: str = "x"
    inner: Inner = field(default_factory=Inner)
    size: tuple[int, int] = (640, 480)
    out: Path | None = None


def test_defaults_and_nested_values():
    cfg = config.from_dict(Outer, {"seed": 3, "inner": {"resolution": 1}, "size": [1280, 720]})
    assert cfg == Outer(seed=3, inner=Inner(resolution=1.0), size=(1280, 720))
    assert isinstance(cfg.inner.resolution, float)


def test_round_trip_through_yaml(tmp_path):
    cfg = Outer(seed=9, inner=Inner(mode="narrow"), out=Path("/tmp/x"))
    path = tmp_path / "c.yaml"
    import yaml

    path.write_text(yaml.safe_dump(config.to_dict(cfg)))
    assert config.load_yaml(Outer, path) == cfg


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"sede": 1}, r"unknown keys \['sede'\]"),
        ({"seed": 1.5}, "seed: expected an integer"),
        ({"seed": True}, "seed: expected an integer"),
        ({"inner": {"resolution": "fine"}}, "inner.resolution: expected a number"),
        ({"inner": {"mode": "medium"}}, "inner.mode: expected one of"),
        ({"inner": 3}, "inner: expected a mapping"),
        ({"size": [1, 2, 3]}, "size: expected 2 items"),
    ],
)
def test_rejections_name_the_key(data, match):
    with pytest.raises(ValueError, match=match):
        config.from_dict(Outer, data)


def test_yaml_errors_name_the_file(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("seed: many\n")
    with pytest.raises(ValueError, match=r"bad.yaml: seed: expected an integer"):
        config.load_yaml(Outer, path)
