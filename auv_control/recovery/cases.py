"""The recovery scenarios of paper 001 Fig. 12 as data: ``recovery_a``, ``_b`` and ``_c``.

The launch vessel heads north (``vessel_heading_deg = 0``) with its winch at the
NED origin; the AUVDH is lowered there to 1 m and waits 10 m astern at 5 m,
facing away from the vessel (south). The incoming AUV (``vectored8``) runs a
straight line towards that station heading north (head-on into the hoop) at
0.8 m/s from 70 m:

* ``recovery_a``: the AUV's path turned by a yaw misalignment (Fig. 12 a);
* ``recovery_b``: the path shifted sideways by a sway offset (Fig. 12 b);
* ``recovery_c``: both (Fig. 12 c).

The current flows at 45 deg across the approach (from the AUVDH's bow
quarter while it faces the AUV: it holds about 1.15 m/s there, 1.24 m/s at
37.5 deg off the bow, ``auv_control.capability``) at 0.5, 1.0 or 1.5 m/s. A seed draws the jitter:
the current direction within +-30 deg, the AUV's heading, sway and start
distance within their ranges, and every noise source (USBL, navigation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

#: Current speeds of the issue's table, m/s.
CURRENT_SPEEDS = (0.5, 1.0, 1.5)


class CaseError(ValueError):
    """An unknown case or a bad case setting (the message names it)."""


@dataclass(frozen=True)
class Jitter:
    """Half-widths of the uniform jitter a seed draws (0: none)."""

    current_direction_deg: float = 30.0
    approach_yaw_deg: float = 3.0
    sway_m: float = 0.5
    start_distance_m: float = 5.0


@dataclass(frozen=True)
class RecoveryCase:
    """Everything one recovery run needs (no ROS)."""

    name: str
    yaw_misalignment_deg: float = 0.0  #: the AUV's path heading off the nominal
    sway_offset_m: float = 0.0  #: the AUV's path shifted to the right of the nominal
    current_speed: float = 0.5  #: m/s
    current_across_deg: float = 45.0  #: current direction off the approach heading
    seed: int = 0
    jitter: Jitter = field(default_factory=Jitter)
    vessel_heading_deg: float = 0.0
    winch_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    aft_clearance_m: float = 10.0  #: m astern of the winch
    mission_depth_m: float = 5.0
    auvdh_start_depth_m: float = 1.0
    auv_speed: float = 0.8  #: m/s over ground
    start_distance_m: float = 70.0  #: m before the station along the AUV's path
    overshoot_m: float = 30.0  #: m past the station before the AUV turns back
    passes: int = 2  #: the AUV runs the line twice (a second attempt) if not captured
    rate_hz: float = 50.0
    max_duration_s: float = 320.0
    #: paper 000's NFTSMC: paper 001's SMC loses the AUVDH's attitude in currents beyond
    #: what it holds (pitch past 40 deg at 1.0 m/s broadside), NFTSMC keeps it
    auvdh_controller: str = "nftsmc"
    auvdh_nav: str = "ekf"
    auv_controller: str = "nftsmc"
    auv_nav: str = "ground_truth"
    tether: str = "off"  #: the AUVDH's tether (``off`` / ``surrogate``)

    def __post_init__(self) -> None:
        for key in ("current_speed", "auv_speed", "start_distance_m", "rate_hz",
                    "max_duration_s"):
            value = getattr(self, key)
            if not (math.isfinite(value) and (value > 0 or key == "current_speed")
                    and value >= 0):
                raise CaseError(f"{self.name}: {key} must be positive, got {value}")

    @property
    def station_ned(self) -> np.ndarray:
        """Where the AUVDH waits: astern of the winch at mission depth."""
        psi = math.radians(self.vessel_heading_deg)
        p = np.asarray(self.winch_ned, dtype=float) - self.aft_clearance_m * np.array(
            [math.cos(psi), math.sin(psi), 0.0])
        return np.array([p[0], p[1], self.mission_depth_m])

    def drawn(self) -> DrawnCase:
        """The case with its seed's jitter applied."""
        rng = np.random.default_rng([self.seed, 18])
        j = self.jitter
        u = rng.uniform(-1.0, 1.0, 4)
        approach = self.vessel_heading_deg + self.yaw_misalignment_deg + j.approach_yaw_deg * u[1]
        current_dir = approach + self.current_across_deg + j.current_direction_deg * u[0]
        c = math.radians(current_dir)
        return DrawnCase(
            case=self,
            approach_heading_deg=approach,
            sway_offset_m=self.sway_offset_m + j.sway_m * u[2],
            start_distance_m=self.start_distance_m + j.start_distance_m * u[3],
            current_direction_deg=current_dir,
            current_ned=(self.current_speed * math.cos(c), self.current_speed * math.sin(c), 0.0),
        )


@dataclass(frozen=True)
class DrawnCase:
    """One run's numbers: the case and what its seed drew."""

    case: RecoveryCase
    approach_heading_deg: float
    sway_offset_m: float
    start_distance_m: float
    current_direction_deg: float
    current_ned: tuple[float, float, float]


_CASES = {
    "recovery_a": RecoveryCase("recovery_a", yaw_misalignment_deg=20.0),
    "recovery_b": RecoveryCase("recovery_b", sway_offset_m=4.0),
    "recovery_c": RecoveryCase("recovery_c", yaw_misalignment_deg=20.0, sway_offset_m=4.0),
}


def case_names() -> list[str]:
    """The shipped case names."""
    return list(_CASES)


def make_case(name: str, **overrides: object) -> RecoveryCase:
    """The case ``name`` with fields overridden (``current_speed=1.0``, ``seed=3``, ...)."""
    try:
        base = _CASES[name]
    except KeyError:
        raise CaseError(f"unknown recovery case '{name}'; known: {', '.join(_CASES)}") from None
    unknown = sorted(set(overrides) - set(RecoveryCase.__dataclass_fields__))
    if unknown:
        raise CaseError(f"unknown recovery case field(s) {unknown}")
    return replace(base, **overrides)
