import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:
    import semantic_map_navigation  # noqa: F401  (the catkin devel space provides it)
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))

from semantic_map_navigation.world import load_world  # noqa: E402


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def room(root):
    return load_world(os.path.join(root, "worlds", "room73b2.yaml"))
