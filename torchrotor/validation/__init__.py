"""One validation toolkit: the error type, dataclass field checks and the public-boundary
coercers (numbers, counts and arrays of any real type, converted once to float64)."""

from .errors import NO_VALUE, RotorValidationError, join, short_repr, within
from .fields import integer_field, non_negative_field, number_field, positive_field
from .inputs import (
    BOUNDARY_TOLERANCE,
    FLOAT32_ROUNDING,
    as_float64,
    as_float64_numpy,
    bounded,
    floats,
    integer,
    is_integer,
    is_number,
    real,
    snap,
    snap_tensor,
    speeds_per_member,
    to_float,
    to_int,
    tolerance,
)
from .tables import check_keys, choice_key, integer_key, real_key

__all__ = [
    "check_keys",
    "choice_key",
    "integer_key",
    "real_key",
    "BOUNDARY_TOLERANCE",
    "FLOAT32_ROUNDING",
    "NO_VALUE",
    "RotorValidationError",
    "as_float64",
    "as_float64_numpy",
    "bounded",
    "floats",
    "integer",
    "integer_field",
    "is_integer",
    "is_number",
    "join",
    "non_negative_field",
    "number_field",
    "positive_field",
    "real",
    "short_repr",
    "snap",
    "snap_tensor",
    "speeds_per_member",
    "to_float",
    "to_int",
    "tolerance",
    "within",
]
