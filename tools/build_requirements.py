"""Prints, one per line, what pyproject.toml's build needs before `pip install --no-build-isolation`:
the build-system requirements and the `dev` extra (cmake, ninja, ruff)."""

import tomllib

with open("pyproject.toml", "rb") as stream:
    project = tomllib.load(stream)
for requirement in (
    project["build-system"]["requires"] + project["project"]["optional-dependencies"]["dev"]
):
    print(requirement)
