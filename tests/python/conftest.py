# The Python module's tests (docs/python.md). ctest runs them with PYTHONPATH=build/python and
# BEAMRIDE_BINARY, BEAMRIDE_SOURCE_DIR, BEAMRIDE_BUILD_DIR set (tests/CMakeLists.txt).
import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("BEAMRIDE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BUILD_DIR = pathlib.Path(os.environ.get("BEAMRIDE_BUILD_DIR", SOURCE_DIR / "build"))
BINARY = pathlib.Path(os.environ.get("BEAMRIDE_BINARY", BUILD_DIR / "beamride"))

# The smallest coupled pulse: 4 cells per radius, axisymmetric, stopped at 5 t* (a fraction of a second).
TINY_PULSE = {"vehicle": "type200", "resolution": 4, "mode": "axisymmetric", "max_tstar": 5,
              "end_quiet_tstar": 1, "threads": 1}


@pytest.fixture
def tiny_pulse():
    return dict(TINY_PULSE)
