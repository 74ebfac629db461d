"""Recovery runs as campaign cases: the AUVDH recovering vectored8, one run per case and seed.

A spec with ``runner: recovery`` names runs of the recovery Monte Carlo
(:mod:`auv_control.recovery.monte_carlo`) instead of ``auv-sim`` runs. Its keys:

* ``case``: a shipped recovery case (``recovery_a``, ``recovery_b``, ``recovery_c``);
* ``current_speed``: m/s (its direction is drawn per seed, within +-30 deg of across);
* ``seed``: the run's seed (USBL and navigation noise, current direction, start);
* ``rate``: loop rate, Hz (default the Monte Carlo's, 20 Hz).

Each run is :func:`monte_carlo.run_one` of its :class:`~monte_carlo.RunSpec`, so a
campaign row carries exactly the Monte Carlo's figures (``captured``,
``attempts``, ``lateral_offset_m``, ``hoop_margin_s``, ``failure``, ...). The id
is made as for ``auv-sim`` cases (:func:`case.case_id` of the canonical
configuration, which names the runner).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from typing import Any

from auv_bringup_scripts.campaign.case import Case, case_id
from auv_bringup_scripts.campaign.errors import CaseError
from auv_bringup_scripts.campaign.rows import Row, failed_row, ok_row
from auv_control.recovery.cases import case_names
from auv_control.recovery.monte_carlo import MC_RATE_HZ, METRIC_KEYS, RunSpec, run_one

#: The ``runner`` of a spec whose cases are recovery runs.
RUNNER = "recovery"
#: The keys of a recovery case and their defaults (None: required).
KEYS: dict[str, Any] = {"case": None, "current_speed": None, "seed": 0, "rate": MC_RATE_HZ}


def check_key(key: str) -> str:
    """The key, or :class:`CaseError` listing the known ones."""
    if key not in KEYS:
        raise CaseError(f"unknown key '{key}' for runner: {RUNNER}; known keys: "
                        f"{', '.join(KEYS)}")
    return key


def _number(key: str, value: Any, *, positive: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise CaseError(f"{key} must be a finite number, got {value!r}")
    if value < 0.0 or (positive and value == 0.0):
        raise CaseError(f"{key} must be {'positive' if positive else '>= 0'}, got {value!r}")
    return float(value)


def make_recovery_case(values: Mapping[str, Any]) -> Case:
    """A recovery case from its spec values.

    Raises
    ------
    CaseError
        For an unknown or missing key, an unknown case name or a bad number.
    """
    for key in values:
        check_key(key)
    merged = {**KEYS, **values}
    missing = [k for k, v in merged.items() if v is None]
    if missing:
        raise CaseError(f"a recovery case needs {', '.join(missing)}")
    if merged["case"] not in case_names():
        raise CaseError(f"unknown recovery case {merged['case']!r}; known: "
                        f"{', '.join(case_names())}")
    seed = merged["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CaseError(f"seed must be an integer >= 0, got {seed!r}")
    config = {"runner": RUNNER, "case": str(merged["case"]),
              "current_speed": _number("current_speed", merged["current_speed"],
                                       positive=False),
              "seed": seed, "rate": _number("rate", merged["rate"], positive=True)}
    key = case_id(config)
    argv = tuple(f"--{k.replace('_', '-')}={v}" for k, v in config.items() if k != "runner")
    return Case(id=key, argv=argv, config=config, columns={"id": key, **config})


def is_recovery(case: Case) -> bool:
    """Whether a case is a recovery run."""
    return case.config.get("runner") == RUNNER


def run_recovery_case(case: Case) -> Row:
    """The row of one recovery run (a failed row if it raises)."""
    start = time.perf_counter()
    config = case.config
    try:
        row = run_one(RunSpec(config["case"], config["current_speed"], config["seed"],
                              config["rate"]))
    except Exception as exc:  # noqa: BLE001 - a failed run is data, not a crash
        return failed_row(case, exc, wall_time_s=time.perf_counter() - start)
    return ok_row(case, {k: row[k] for k in METRIC_KEYS},
                  wall_time_s=time.perf_counter() - start)


__all__ = ["KEYS", "RUNNER", "check_key", "is_recovery", "make_recovery_case",
           "run_recovery_case"]
