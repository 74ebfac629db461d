"""The chunk runner: the one place where campaign cases become simulations.

:func:`run_chunk` takes a list of cases and returns one row per case, in the
same order; the executors, the store and the summary only ever call it (via
``worker.run_chunk_task``). It runs the cases one after the other through the
offline runner :func:`auv_control.closed_loop.run`; a vectorised simulator
can take its place behind the same signature, simulating a chunk of cases
that share a :meth:`Case.batch_key` as one batch (the chunks are formed so).

:func:`run_chunk` groups the cases of a chunk by :meth:`Case.batch_key`; a group
of two or more runs as one batch of :func:`auv_control.batch.run_batch` (the
serial runs' results bit for bit, many times faster), a single case or a batch the
batch simulator does not support runs through the serial runner. A case that raises
(in a batch or alone) is recorded as a failed row with its error; it never stops
the chunk.
"""

from __future__ import annotations

import argparse
import time

from auv_bringup_scripts.campaign import options
from auv_bringup_scripts.campaign.case import Case
from auv_bringup_scripts.campaign.errors import CaseError
from auv_bringup_scripts.campaign.recovery_cases import is_recovery, run_recovery_case
from auv_bringup_scripts.campaign.rows import Row, failed_row, final_figures, ok_row
from auv_control.batch import BatchError, FailedRun, run_batch
from auv_control.closed_loop import SimConfig, run

#: Cases per chunk this runner prefers: a batch of this size runs near its best throughput
#: per core, and a crash loses at most this many runs.
PREFERRED_CHUNK = 125

#: ``auv-sim`` options that :func:`sim_config` passes on to :class:`SimConfig`.
MAPPED_OPTIONS = frozenset({
    "vehicle", "controller", "scenario", "scenario_params", "duration", "rate", "seed",
    "current", "mismatch", "gains", "tether", "nav", "no_allocator", "no_thruster_dynamics",
    "no_dead_band", "metrics_from", "waves", "current_turn", "controller_current", "seabed",
    "magnetic_field", "ekf_params"})
#: The SimConfig fields of ``--current-turn DEG,SECONDS,START``.
TURN_FIELDS = ("current_turn_deg", "current_turn_duration", "current_turn_start")


def _check_all_mapped(args: argparse.Namespace) -> None:
    for name, action in options.option_actions().items():
        if name not in MAPPED_OPTIONS and getattr(args, name) != action.default:
            raise CaseError(f"--{name.replace('_', '-')} is an auv-sim option that the "
                            f"campaign runner does not pass on yet")


def sim_config(case: Case) -> SimConfig:
    """The :class:`SimConfig` of a case, as ``auv-sim`` builds it from the same options.

    Raises
    ------
    CaseError
        For an ``auv-sim`` option it cannot pass on.
    """
    args = options.parse(list(case.argv))
    _check_all_mapped(args)
    return SimConfig(
        vehicle=args.vehicle, controller=args.controller, scenario=args.scenario,
        duration=args.duration, rate=args.rate, seed=args.seed, current_ned=args.current,
        model_mismatch=args.mismatch, allocator=not args.no_allocator,
        thruster_dynamics=not (args.no_allocator or args.no_thruster_dynamics),
        tether=args.tether, nav=args.nav, metrics_from=args.metrics_from,
        gains=args.gains, scenario_params=args.scenario_params,
        thruster_dead_band=not args.no_dead_band, waves=args.waves,
        controller_current=args.controller_current, seabed=args.seabed,
        magnetic_field=args.magnetic_field, ekf=args.ekf_params,
        **({} if args.current_turn is None
           else dict(zip(TURN_FIELDS, args.current_turn, strict=True))))


def run_case(case: Case) -> Row:
    """Simulate one case and score it; any exception gives a failed row."""
    start = time.perf_counter()
    try:
        result = run(sim_config(case))
        metrics = {**result.metrics, **final_figures(result.x, result.x_ref)}
    except Exception as exc:  # noqa: BLE001 - a failed run is data, not a crash
        return failed_row(case, exc, wall_time_s=time.perf_counter() - start)
    return ok_row(case, metrics, wall_time_s=time.perf_counter() - start)


def _batch_rows(cases: list[Case]) -> list[Row]:
    """Rows of cases that share a batch key, simulated as one batch."""
    start = time.perf_counter()
    configs = []
    for case in cases:
        configs.append(sim_config(case))
    outcomes = run_batch(configs)
    wall = (time.perf_counter() - start) / len(cases)
    rows = []
    for case, outcome in zip(cases, outcomes, strict=True):
        if isinstance(outcome, FailedRun):
            rows.append(failed_row(case, outcome.error, wall_time_s=wall))
            continue
        metrics = {**outcome.metrics, **final_figures(outcome.x, outcome.x_ref)}
        rows.append(ok_row(case, metrics, wall_time_s=wall))
    return rows


def _group(cases: list[Case]) -> list[list[int]]:
    groups: dict[str, list[int]] = {}
    for i, case in enumerate(cases):
        groups.setdefault(case.batch_key(), []).append(i)
    return list(groups.values())


def run_chunk(cases: list[Case]) -> list[Row]:
    """One row per case, in order: each group of cases sharing a batch key as one batch
    (see the module docstring), single cases through the serial runner, recovery cases
    through the recovery Monte Carlo's run (:mod:`recovery_cases`)."""
    rows: list[Row | None] = [None] * len(cases)
    for group in _group(cases):  # a recovery case's key names its runner: groups are one kind
        members = [cases[i] for i in group]
        out = None
        if is_recovery(members[0]):
            out = [run_recovery_case(case) for case in members]
        elif len(members) > 1:
            try:
                out = _batch_rows(members)
            except (BatchError, CaseError):
                out = None  # not a batch the simulator supports: run them one by one
            except Exception:  # noqa: BLE001 - the serial runner still gives every row
                out = None
        if out is None:
            out = [run_case(case) for case in members]
        for i, row in zip(group, out, strict=True):
            rows[i] = row
    return rows
