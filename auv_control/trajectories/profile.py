"""Minimum-jerk (quintic) time profiles shared by the scenarios.

The rest-to-rest minimum-jerk profile (Flash & Hogan 1985) on the normalised
time ``tau in [0, 1]`` is the quintic

.. math:: s(\\tau) = 10\\tau^3 - 15\\tau^4 + 6\\tau^5,

with ``s(0) = 0``, ``s(1) = 1`` and zero first and second derivatives at both
ends. Its peaks are ``max s' = 15/8`` (at ``tau = 1/2``) and
``max |s''| = 10 / sqrt(3)`` (at ``tau = 1/2 -+ sqrt(3)/6``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

#: Peak of ds/dtau of the minimum-jerk quintic.
PEAK_RATE = 15.0 / 8.0
#: Peak of |d2s/dtau2| of the minimum-jerk quintic.
PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)


class Profile(NamedTuple):
    """A scalar profile and its first two time derivatives."""

    value: float
    rate: float
    acceleration: float


def min_jerk(tau: float) -> Profile:
    """Minimum-jerk quintic ``s`` and its derivatives with respect to ``tau``.

    ``tau`` is clipped to ``[0, 1]`` (before the start and after the end the
    profile is at rest at 0 and 1).
    """
    x = min(1.0, max(0.0, float(tau)))
    x2 = x * x
    return Profile(
        value=x2 * x * (10.0 - 15.0 * x + 6.0 * x2),
        rate=30.0 * x2 * (1.0 - 2.0 * x + x2),
        acceleration=60.0 * x * (1.0 - 3.0 * x + 2.0 * x2),
    )


def min_jerk_scaled(t: float, duration: float) -> Profile:
    """Minimum-jerk profile over ``[0, duration]`` with derivatives in physical time."""
    if duration <= 0.0:
        return Profile(1.0 if t >= 0.0 else 0.0, 0.0, 0.0)
    p = min_jerk(t / duration)
    return Profile(p.value, p.rate / duration, p.acceleration / duration**2)


def smooth_ramp(t: float, ramp_time: float) -> Profile:
    """Travelled fraction of a rate ramp: the integral of the minimum-jerk profile.

    Returns ``S(t)`` with ``S' = s(t / ramp_time)`` (so the rate rises smoothly
    from 0 to 1 over ``ramp_time``) and ``S'' = s'(t / ramp_time) / ramp_time``:
    ``S(tau T) = T (5/2 tau^4 - 3 tau^5 + tau^6)``. Beyond the ramp the rate is 1.
    At the end of the ramp ``S = T / 2``.
    """
    if ramp_time <= 0.0:
        return Profile(max(0.0, t), 1.0 if t >= 0.0 else 0.0, 0.0)
    if t <= 0.0:
        return Profile(0.0, 0.0, 0.0)
    if t >= ramp_time:
        return Profile(0.5 * ramp_time + (t - ramp_time), 1.0, 0.0)
    x = t / ramp_time
    x4 = x**4
    p = min_jerk(x)
    return Profile(ramp_time * x4 * (2.5 - 3.0 * x + x * x), p.value, p.rate / ramp_time)


def ramped_progress(t: float, *, length: float, rate: float, ramp_time: float) -> Profile:
    """Progress along a path of ``length`` at ``rate``, starting and stopping smoothly.

    The rate rises from 0 to ``rate`` over ``ramp_time`` (:func:`smooth_ramp`),
    stays there, and falls back to 0 over the last ``ramp_time``; the whole
    takes :func:`ramped_duration` and needs ``length >= rate * ramp_time``.
    """
    duration = ramped_duration(length=length, rate=rate, ramp_time=ramp_time)
    if t <= duration - ramp_time:
        p = smooth_ramp(t, ramp_time)
        return Profile(rate * p.value, rate * p.rate, rate * p.acceleration)
    p = smooth_ramp(duration - t, ramp_time)
    return Profile(length - rate * p.value, rate * p.rate, -rate * p.acceleration)


def ramped_duration(*, length: float, rate: float, ramp_time: float) -> float:
    """Duration of :func:`ramped_progress`: ``2 T_r + (length - rate T_r) / rate``."""
    if rate * ramp_time > length * (1.0 + 1e-12):
        raise ValueError(f"a path of length {length:.6g} is shorter than its speed-up and "
                         f"slow-down distance {rate * ramp_time:.6g}")
    return 2.0 * ramp_time + (length - rate * ramp_time) / rate
