"""The README's Python examples run as written, in order, in one namespace (a user's session).

Two blocks are only compiled, not run: the planning example and the whole trial build the paper's
5000-node roadmaps (minutes on two cores, then cached); the same calls run on small roadmaps in
test_manipulation_planner.py and test_pipeline.py.
"""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"
# Phrases that mark the blocks that build full-size roadmaps.
FULL_ROADMAPS = ("ManipulationPlanner(", "run_trial(")


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


def test_the_readme_examples_run_as_written(tmp_path, monkeypatch):
    blocks = python_blocks()
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)  # record.write_json and friends write here
    namespace: dict = {}
    ran = 0
    try:
        for i, block in enumerate(blocks):
            code = compile(block, f"README.md python block {i}", "exec")
            if any(phrase in block for phrase in FULL_ROADMAPS):
                continue
            exec(code, namespace)
            ran += 1
    finally:
        if "world" in namespace:
            namespace["world"].close()
    assert ran >= 4
    # What the walkthrough computed is what it says it is.
    model, world = namespace["model"], namespace["world"]
    assert model.num_observed > 0 and model.num_unobserved > 0
    assert model.resolution == 0.004
    assert len(namespace["scores"]) == 2 and min(namespace["scores"]) >= 0
    assert namespace["vacuum"] and namespace["fingers"] and namespace["over_s"]
    # S u U from one view is larger than S: what fits it fits S too.
    assert len(namespace["placements"]) <= len(namespace["over_s"])
    np.testing.assert_allclose(namespace["points"][:, 2], 1.2, atol=1e-9)  # the flat depth
    assert world.opening.contains(np.array([world.opening.T_world_opening[:3, 3]]))[0]
    assert namespace["decision"].kind in ("keep", "correct", "replan", "tracking_failure")
