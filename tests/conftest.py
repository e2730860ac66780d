import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAPER_ROTOR = ROOT / "data" / "turbine_generator.toml"


@pytest.fixture(scope="session")
def paper_rotor():
    from torchrotor import Rotor

    return Rotor.from_toml(PAPER_ROTOR)


# CI runs the property tests on a fixed example set (reproducible); locally they explore.
try:
    from hypothesis import settings

    settings.register_profile("ci", derandomize=True, print_blob=True)
    if os.environ.get("CI"):
        settings.load_profile("ci")
except ImportError:  # pragma: no cover
    pass
