"""Shared settings of the Python tests: ctest puts the built package on
PYTHONPATH and names the colonsim binary in COLONSIM_BIN."""
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CHECKPOINT = os.path.join(ROOT, "assets", "policies", "dvc_c0.ckpt")


def short(horizon_steps=5, **env):
    """A root config (as a dict) with a short horizon."""
    return {"env": dict(horizon_steps=horizon_steps, **env)}


@pytest.fixture
def colonsim_bin():
    path = os.environ.get("COLONSIM_BIN", os.path.join(ROOT, "build", "src", "app", "colonsim"))
    assert os.access(path, os.X_OK), f"no colonsim binary at {path} (set COLONSIM_BIN)"
    return path
