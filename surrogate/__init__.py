"""A Lightning surrogate of torchrotor's coupled frequencies, for fast what-if queries.

from . import Surrogate
s = Surrogate.load("runs/surrogate/best.ckpt")
s.predict({"rim_radius_outer": 1.80, "bearing_k": 2.4e9}, rpm=[0, 1500, 3000]).frequencies_hz
"""

from .query import DomainError, Prediction, Surrogate

__all__ = ["Surrogate", "Prediction", "DomainError"]
