"""The shipped surrogate against the exact solver today (issue 15, item 1): a change to the
solver, the design space or the model that invalidates the shipped file fails here."""

import hashlib
import json

import numpy as np
import torch

from surrogate import Surrogate
from surrogate.files import SHIPPED
from surrogate.targets import exact_branches

#: fresh designs for this test: neither the training dataset's seed (0) nor the check's (7919)
SEED = 271


def test_the_shipped_file_is_the_one_its_record_describes():
    record = json.loads(SHIPPED.with_suffix(".json").read_text())
    assert hashlib.sha256(SHIPPED.read_bytes()).hexdigest() == record["sha256"]
    assert SHIPPED.stat().st_size < 5e6  # a few MB at most
    s = Surrogate.load()
    assert s.meta["provenance"]["dataset_manifest_sha256"] == record["dataset_manifest_sha256"]
    assert s.meta["provenance"]["command"].startswith("python train.py fit --config data/surrogate.yaml")
    assert s.space.name == "turbine_generator" and s.branches == tuple(
        [f"F{k}" for k in range(1, 6)] + [f"B{k}" for k in range(1, 6)]
    )


def test_the_shipped_model_agrees_with_the_exact_solver_between_training_speeds():
    s = Surrogate.load()
    values = s.space.with_seed(SEED).sample(6)
    rng = np.random.default_rng(SEED)
    rpm = np.sort(rng.uniform(s.space.speed.rpm_low, s.space.speed.rpm_high, 4))
    exact, _ = exact_branches(s.space, values, rpm, s.n_per_whirl)
    p = s.predict(torch.as_tensor(values), rpm=torch.as_tensor(rpm))
    rel = (np.abs(p.frequencies_hz.numpy() - exact) / np.abs(exact)).reshape(-1)
    # the check's goals on 2600 queries are p95 <= 0.1 %, max <= 0.5 % (docs/surrogate.md has
    # what it measured); 240 values here: median 0.05 %, max 1 %
    assert np.median(rel) < 5e-4 and rel.max() < 1e-2, (np.median(rel), rel.max())
    assert (np.sign(p.frequencies_hz.numpy()) == np.sign(exact)).all()  # whirl directions
    inside = (rel <= p.band.numpy().reshape(-1)).mean()
    assert inside >= 0.8, inside  # the 95 % band, on few values
