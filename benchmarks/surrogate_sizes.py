"""How the surrogate's error falls with the number of training geometries (a learning curve).

    python benchmarks/surrogate_sizes.py runs/tg --sizes 820,1640,3280 --epochs 300 --threads 1

Trains the shipped configuration (data/surrogate.yaml's network) on nested subsets of the
training geometries (the validation and test geometries stay the same) and prints the median /
p95 / max relative error of the ten branches on the test geometries (their rows are at the
dataset's stratified speeds: between any two training speeds).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import lightning as L
import torch
import yaml

from surrogate.data import FrequencyData
from surrogate.model import FrequencySurrogate

CONFIG = Path(__file__).resolve().parents[1] / "data" / "surrogate.yaml"


def run(data_dir, n_geometries, epochs):
    config = yaml.safe_load(CONFIG.read_text())
    L.seed_everything(config["seed_everything"], workers=True)
    dm = FrequencyData(**{**config["data"], "data_dir": data_dir}, max_train_geometries=n_geometries)
    model = FrequencySurrogate(dm.n_inputs, dm.n_outputs, log_features=dm.log_features, **config["model"])
    trainer = L.Trainer(
        max_epochs=epochs,
        accelerator="cpu",
        deterministic=True,
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
    )
    t0 = time.perf_counter()
    trainer.fit(model, dm)
    X, Y, _ = dm.parts["test"]
    with torch.no_grad():
        f, _ = model.eval()(X)
    rel = ((f - Y.abs()).abs() / Y.abs()).flatten()
    return len(torch.unique(torch.as_tensor(dm.parts["train"][2]))), rel, time.perf_counter() - t0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("data_dir")
    p.add_argument("--sizes", default="820,1640,3280")
    p.add_argument("--epochs", type=int, default=300)
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    print(
        f"{'train geometries':>16} {'median':>9} {'p95':>9} {'max':>9} {'time':>7}"
        f"   (test geometries, 10 branches, {args.epochs} epochs, {args.threads} thread(s))",
        flush=True,
    )
    for n in (int(v) for v in args.sizes.split(",")):
        g, rel, t = run(args.data_dir, n, args.epochs)
        q = torch.quantile(rel, torch.tensor([0.5, 0.95], dtype=rel.dtype))
        print(f"{g:16d} {q[0]:9.2e} {q[1]:9.2e} {rel.max():9.2e} {t:6.0f}s", flush=True)


if __name__ == "__main__":
    main()
