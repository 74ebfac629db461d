"""The recovery mission's data: its phases, its settings, timeline entries and commands.

Shared by the supervisor (:mod:`auv_control.recovery.supervisor`, which also
exports these names) and whoever reads its timeline; pure data, no logic but
the station's geometry.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from auv_control.recovery.track import TrackParams

FloatArray = NDArray[np.float64]


class Phase(enum.Enum):
    """Phases of the recovery mission."""

    STANDBY = "standby"
    DESCEND = "descend"
    DETECT = "detect"
    ALIGN = "align"
    CAPTURE = "capture"
    REATTEMPT = "reattempt"
    HOLD = "hold"
    ASCEND = "ascend"
    DONE = "done"


@dataclass(frozen=True)
class SupervisorParams:
    """The mission's settings (SI, degrees only where the name says so)."""

    launch_position_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)  #: winch, m
    vessel_heading_deg: float = 0.0  #: the launch vessel's heading; its aft is behind it
    aft_clearance_m: float = 10.0  #: m, how far astern of the winch the AUVDH waits
    mission_depth_m: float = 5.0  #: m
    start_time_s: float = 0.0  #: s, end of standby
    arrival_tolerance_m: float = 1.0  #: m, station reached (horizontal and depth)
    descend_timeout_s: float = 45.0  #: s, at depth but held off the station (a current
    #: it cannot hold there): detect from where it is
    deploy_range_m: float = 50.0  #: m, close the hoop at this range (paper 001)...
    deploy_time_to_arrival_s: float = 33.0  #: s, ...or this time to arrival
    min_closing_speed: float = 0.2  #: m/s, slower is not an approach
    passed_margin_m: float = 2.0  #: m, AUV this far past the hoop plane: passage over
    max_attempts: int = 2  #: paper 001: a second attempt
    lost_fix_s: float = 8.0  #: s without a good fix in align / capture: hold
    abort_s: float = 30.0  #: s without a good fix in hold: ascend
    reattempt_timeout_s: float = 120.0  #: s without a new approach: ascend
    surface_depth_m: float = 0.3  #: m, depth of the ascent's end near the winch
    min_current: float = 0.1  #: m/s, weaker currents leave the waiting heading alone
    setpoint_step_m: float = 0.05  #: m, smallest setpoint change worth a re-plan
    setpoint_step_deg: float = 1.0  #: deg, the same in heading
    #: an aligned setpoint moves only when the path estimate moved by more than this many
    #: of its own standard deviations (else the move is as likely noise as news, and at
    #: 1 m/s of current each sway costs thrust the AUVDH does not have to spare)
    setpoint_sigma_gate: float = 2.0
    #: the AUVDH's holding polar: (direction the current flows towards, deg from the bow,
    #: 0..180, the vehicle symmetric port/starboard; holdable m/s), as
    #: :func:`auv_control.capability.holdable_polar` gives it; empty: no heading bias
    holding_polar: tuple[tuple[float, float], ...] = ()
    #: s before the AUV's arrival at which the AUVDH turns to face its path when facing
    #: it would not hold the known current (it waits at the heading nearby where it
    #: holds most until then); 0: it faces the path throughout
    face_lead_s: float = 0.0
    track: TrackParams = field(default_factory=TrackParams)

    @property
    def station_ned(self) -> FloatArray:
        """Where the AUVDH waits: ``aft_clearance_m`` astern of the winch, at mission depth."""
        psi = math.radians(self.vessel_heading_deg)
        p = np.asarray(self.launch_position_ned, dtype=float) - self.aft_clearance_m * np.array(
            [math.cos(psi), math.sin(psi), 0.0])
        return np.array([p[0], p[1], self.mission_depth_m])


@dataclass(frozen=True)
class Transition:
    """One entry of the mission's timeline."""

    time: float
    source: Phase
    target: Phase
    reason: str


@dataclass(frozen=True)
class Event:
    """A notable input (a bad fix, a lost track): ``level`` is ``warn`` or ``info``."""

    time: float
    level: str
    text: str


@dataclass(frozen=True)
class Command:
    """What the supervisor asks for at one step."""

    phase: Phase
    setpoint_position: FloatArray  #: NED, m
    setpoint_quaternion: FloatArray  #: [w, x, y, z] body -> NED
    new_setpoint: bool  #: the setpoint changed enough to send (re-plan)
    hoop_deploy: bool
    attempt: int
