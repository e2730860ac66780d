"""Units of spin speed and frequency, written once.

The rotor file and the public API take spin speeds in rev/min (rpm), the equations of motion are
written in rad/s (Omega, lambda) and frequencies are reported in Hz.  Each conversion below works
on Python numbers, numpy arrays and torch tensors alike.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
import torch

#: a number, an array or a tensor: each conversion returns the same kind
T = TypeVar("T", float, np.ndarray, torch.Tensor)

#: rad per revolution
TWO_PI = 2 * math.pi
#: 1 rev/min in rad/s
RAD_S_PER_RPM = TWO_PI / 60.0
#: standard gravity, m/s^2
STANDARD_GRAVITY = 9.80665
#: 1 rev/min in rev/s (Hz): an excitation of order n at N rpm is at n N HZ_PER_RPM Hz
HZ_PER_RPM = 1.0 / 60.0


def rpm_to_rad_s(rpm: T) -> T:
    return rpm * RAD_S_PER_RPM


def rad_s_to_rpm(omega: T) -> T:
    return omega / RAD_S_PER_RPM


def rpm_to_hz(rpm: T) -> T:
    return rpm * HZ_PER_RPM


def hz_to_rpm(hz: T) -> T:
    return hz / HZ_PER_RPM


def rad_s_to_hz(omega: T) -> T:
    return omega / TWO_PI


def hz_to_rad_s(hz: T) -> T:
    return hz * TWO_PI
