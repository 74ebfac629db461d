"""Tether of a tethered vehicle: elastic catenary BVP, trained surrogate, body wrench."""

from auv_tether.catenary import (
    TETHER_DEFAULTS,
    CableDrag,
    TetherInputError,
    TetherSolution,
    TetherSolveError,
    axial_stiffness,
    solve,
)

__all__ = [
    "TETHER_DEFAULTS",
    "CableDrag",
    "TetherInputError",
    "TetherSolution",
    "TetherSolveError",
    "axial_stiffness",
    "solve",
]
