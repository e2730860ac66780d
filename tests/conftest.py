import os
from pathlib import Path

import pytest
import torch

torch.set_default_dtype(torch.float64)
ROOT = Path(__file__).resolve().parents[1]
PAPER_ROTOR = ROOT / "data" / "turbine_generator.toml"


@pytest.fixture(scope="session")
def paper_rotor():
    from torchrotor import Rotor
    return Rotor.from_toml(PAPER_ROTOR)
