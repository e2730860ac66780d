"""The surrogate's file: the network's weights, its sizes and what it was trained on, in a plain
torch file (weights_only loadable, no Lightning needed to read it).

`export(checkpoint, path, provenance)` turns a train.py checkpoint into one; `read(path)` reads
either kind.  The shipped model is SHIPPED, made by `python train.py fit --config data/surrogate.yaml`
(its provenance, inside and in SHIPPED's .json twin, says how exactly).
"""

from __future__ import annotations

import hashlib
import inspect
import json
import pickle
from pathlib import Path
from typing import Any

import torch

from .network import FrequencyNetwork

FORMAT = "torchrotor-surrogate/2"

#: the model trained on the shipped design space (data/design_spaces/turbine_generator.toml)
SHIPPED = Path(__file__).resolve().parent / "shipped" / "turbine_generator.pt"

_SIZES = tuple(p for p in inspect.signature(FrequencyNetwork.__init__).parameters if p != "self")


def read(path: str | Path) -> tuple[FrequencyNetwork, dict[str, Any]]:
    """(network, meta) from an exported file or a train.py (Lightning) checkpoint."""
    path = Path(path)
    try:
        data = torch.load(path, map_location="cpu", weights_only=path.suffix != ".ckpt")
    except (RuntimeError, EOFError, OSError, pickle.UnpicklingError) as err:
        if isinstance(err, FileNotFoundError):
            raise
        raise ValueError(f"{path}: not a torchrotor surrogate file ({type(err).__name__})") from err
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a torchrotor surrogate file")
    if "torchrotor_surrogate" in data:  # a Lightning checkpoint of train.py
        sizes = {k: v for k, v in data["hyper_parameters"].items() if k in _SIZES}
        state = {k.removeprefix("network."): v for k, v in data["state_dict"].items() if k.startswith("network.")}
        meta = data["torchrotor_surrogate"]
    elif data.get("format") == FORMAT:
        sizes, state, meta = data["sizes"], data["state_dict"], data["meta"]
    else:
        found = data.get("format", "no format tag")
        raise ValueError(f"{path}: format {found!r} is not a torchrotor surrogate of format {FORMAT!r}")
    if "branches" not in meta:
        raise ValueError(f"{path}: a surrogate of an older format (sorted |f|, no whirl branches); retrain it")
    network = FrequencyNetwork(**sizes)
    network.load_state_dict(state)
    return network.eval(), meta


def export(checkpoint: str | Path, path: str | Path, provenance: dict[str, Any]) -> Path:
    """Write `checkpoint`'s network (band calibrated) with its meta and `provenance` to `path`
    (and the provenance, readable, to path.json)."""
    network, meta = read(checkpoint)
    if bool(network.band_scale.isnan().any()):
        raise ValueError(f"{checkpoint}: the band is not calibrated (FrequencyNetwork.calibrate)")
    sizes = dict(network.sizes)
    meta = json.loads(json.dumps({**meta, "provenance": provenance}, default=str))  # plain types only
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"format": FORMAT, "sizes": sizes, "state_dict": network.state_dict(), "meta": meta}, path)
    record = {**provenance, "sha256": hashlib.sha256(path.read_bytes()).hexdigest(), "bytes": path.stat().st_size}
    path.with_suffix(".json").write_text(json.dumps(record, indent=1) + "\n")
    return path
