"""Monte Carlo of the recovery: capture rates over seeds per case and current, in processes.

Each run is :func:`auv_control.recovery.offline.simulate` of a case with its own
seed (USBL noise, navigation noise, the current's direction within +-30 deg, the
AUV's jittered start); runs are spread over worker processes
(:class:`concurrent.futures.ProcessPoolExecutor`) and come back as rows of
metrics. :func:`markdown_table` gives the capture-rate table with a 95 %
Wilson interval, :func:`failure_modes` counts why runs failed, and
:func:`document_lines` is the section the reproduction report includes.

``python -m auv_control.recovery.monte_carlo --seeds 50 --current 0.5 --workers 2``
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auv_control.recovery.cases import CURRENT_SPEEDS, case_names, make_case
from auv_control.recovery.offline import simulate

#: Default rate of the Monte Carlo's loops, Hz (the runner's own default is 50 Hz).
MC_RATE_HZ = 20.0
#: Keys of a row besides the run's metrics.
ROW_KEYS = ("case", "current_speed", "seed")
#: The figures of a row (its keys after :data:`ROW_KEYS`, less ``wall_time_s``).
METRIC_KEYS = ("current_across_deg", "captured", "attempts", "lateral_offset_m",
               "heading_misalignment_deg", "relative_speed_mps", "hoop_margin_s",
               "detection_range_m", "failure", "passages", "final_phase", "sim_time_s")


@dataclass(frozen=True)
class RunSpec:
    """One run of the Monte Carlo."""

    case: str
    current_speed: float
    seed: int
    rate_hz: float = MC_RATE_HZ


def run_one(spec: RunSpec) -> dict[str, Any]:
    """The metrics row of one run (top level, so worker processes can import it)."""
    result = simulate(make_case(spec.case, current_speed=spec.current_speed, seed=spec.seed,
                                rate_hz=spec.rate_hz))
    drawn = result.drawn
    return {"case": spec.case, "current_speed": spec.current_speed, "seed": spec.seed,
            "current_across_deg": drawn.current_direction_deg - drawn.approach_heading_deg,
            **result.metrics}


def specs(cases: Sequence[str], currents: Sequence[float], seeds: int, *, first_seed: int = 0,
          rate_hz: float = MC_RATE_HZ, seed_major: bool = False) -> list[RunSpec]:
    """Every (case, current, seed) combination; ``seed_major``: seed by seed (every case
    and current of a seed together), so that a run cut short covers them all alike."""
    seed_range = range(first_seed, first_seed + seeds)
    if seed_major:
        return [RunSpec(c, float(v), s, rate_hz) for s in seed_range for v in currents
                for c in cases]
    return [RunSpec(c, float(v), s, rate_hz) for v in currents for c in cases
            for s in seed_range]


def run_all(runs: Sequence[RunSpec], *, workers: int = 1,
            progress: Callable[[int, int, dict[str, Any]], None] | None = None
            ) -> list[dict[str, Any]]:
    """Rows of all ``runs`` (in their order), over ``workers`` processes (1: in process)."""
    rows: list[dict[str, Any] | None] = [None] * len(runs)
    if workers <= 1:
        for k, spec in enumerate(runs):
            rows[k] = run_one(spec)
            if progress is not None:
                progress(k + 1, len(runs), rows[k])
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(run_one, spec): k for k, spec in enumerate(runs)}
            for done, future in enumerate(as_completed(futures), start=1):
                rows[futures[future]] = future.result()
                if progress is not None:
                    progress(done, len(runs), rows[futures[future]])
    return [r for r in rows if r is not None]


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion (Wilson 1927)."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def _groups(rows: Iterable[dict[str, Any]]) -> dict[tuple[str, float], list[dict[str, Any]]]:
    out: dict[tuple[str, float], list[dict[str, Any]]] = {}
    for row in rows:
        out.setdefault((row["case"], float(row["current_speed"])), []).append(row)
    return dict(sorted(out.items(), key=lambda kv: (kv[0][1], kv[0][0])))


def _median(values: list[float]) -> float:
    finite = sorted(v for v in values if math.isfinite(v))
    if not finite:
        return math.nan
    mid = len(finite) // 2
    return finite[mid] if len(finite) % 2 else 0.5 * (finite[mid - 1] + finite[mid])


def _cell(value: float, digits: int) -> str:
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def markdown_table(rows: Iterable[dict[str, Any]]) -> list[str]:
    """The capture-rate table: one line per case and current."""
    lines = ["| case | current (m/s) | runs | captured | rate | 95 % interval | 2nd attempt "
             "captures | median lateral (m) | median misalignment (deg) | median margin (s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for (case, current), group in _groups(rows).items():
        n = len(group)
        hits = [r for r in group if r["captured"]]
        low, high = wilson_interval(len(hits), n)
        second = sum(1 for r in hits if r["attempts"] >= 2)
        lines.append(
            f"| {case} | {current:.1f} | {n} | {len(hits)} | {100 * len(hits) / n:.0f} % | "
            f"{100 * low:.0f}-{100 * high:.0f} % | {second} | "
            f"{_cell(_median([r['lateral_offset_m'] for r in hits]), 3)} | "
            f"{_cell(_median([abs(r['heading_misalignment_deg']) for r in hits]), 1)} | "
            f"{_cell(_median([r['hoop_margin_s'] for r in hits]), 1)} |")
    return lines


def failure_modes(rows: Iterable[dict[str, Any]]) -> list[str]:
    """Why the runs failed, counted per case and current (reasons without their numbers)."""
    lines = []
    for (case, current), group in _groups(rows).items():
        reasons = Counter(r["failure"].split(" (")[0] for r in group if not r["captured"])
        if reasons:
            text = "; ".join(f"{why}: {count}" for why, count in reasons.most_common())
            lines.append(f"- {case} at {current:.1f} m/s: {text}")
    return lines or ["- none"]


#: Bins (deg) of the current's angle across the approach, for :func:`angle_lines`.
ANGLE_BINS = ((15.0, 30.0), (30.0, 60.0), (60.0, 75.0))


def angle_lines(rows: Iterable[dict[str, Any]]) -> list[str]:
    """Captures by the current's angle across the approach (the angle off the AUVDH's bow
    while it faces the path), per current speed: where its holding runs out."""
    lines = ["| current (m/s) | " + " | ".join(f"{lo:.0f}-{hi:.0f} deg" for lo, hi in ANGLE_BINS)
             + " |", "|---|" + "---|" * len(ANGLE_BINS)]
    by_speed: dict[float, list[dict[str, Any]]] = {}
    for row in rows:
        if "current_across_deg" in row:
            by_speed.setdefault(float(row["current_speed"]), []).append(row)
    for speed, group in sorted(by_speed.items()):
        cells = []
        for k, (lo, hi) in enumerate(ANGLE_BINS):
            last = k == len(ANGLE_BINS) - 1  # the last bin holds its upper edge
            inside = [r for r in group if lo <= abs(r["current_across_deg"]) < hi
                      or (last and abs(r["current_across_deg"]) == hi)]
            cells.append(f"{sum(bool(r['captured']) for r in inside)} of {len(inside)}")
        lines.append(f"| {speed:.1f} | " + " | ".join(cells) + " |")
    return lines


def document_lines(rows: Sequence[dict[str, Any]], *, wall_time_s: float | None = None,
                   workers: int = 1) -> list[str]:
    """The Monte Carlo section of a report: the table, the failure modes, how it ran."""
    seeds = sorted({r["seed"] for r in rows})
    rate = sorted({r.get("rate_hz", MC_RATE_HZ) for r in rows})
    lines = ["### Recovery capture rate (offline, AUVDH on EKF + USBL)", "",
             f"{len(rows)} runs, seeds {seeds[0]}-{seeds[-1]} per case and current, loops at "
             f"{rate[0]:g} Hz; the current's direction drawn within +-30 deg of 45 deg across "
             "the approach, the AUV's heading, sway and start jittered.", ""]
    lines += markdown_table(rows) + ["", "Failure modes:", ""] + failure_modes(rows)
    lines += ["", "Captures by the current's angle across the approach:", ""] + angle_lines(rows)
    if wall_time_s is not None:
        lines += ["", f"Wall time {wall_time_s:.0f} s over {workers} process(es)."]
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: run the Monte Carlo, print the table, write the rows as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", action="append", choices=case_names(),
                        help="case (repeat; default all)")
    parser.add_argument("--current", action="append", type=float,
                        help=f"current speed, m/s (repeat; default {CURRENT_SPEEDS})")
    parser.add_argument("--seeds", type=int, default=50, help="seeds per case and current")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--rate", type=float, default=MC_RATE_HZ, help="loop rate, Hz")
    parser.add_argument("--workers", type=int, default=2, help="processes")
    parser.add_argument("--out", type=Path, help="write the rows here (JSON)")
    parser.add_argument("--seed-major", action="store_true",
                        help="run seed by seed (a run cut short covers every case alike)")
    parser.add_argument("--rows-jsonl", type=Path,
                        help="append each row here (JSON lines) as soon as it is done")
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.workers < 1 or args.rate <= 0:
        parser.error("--seeds, --workers and --rate must be positive")
    runs = specs(args.case or case_names(), args.current or CURRENT_SPEEDS, args.seeds,
                 first_seed=args.first_seed, rate_hz=args.rate, seed_major=args.seed_major)
    start = time.perf_counter()

    def progress(done: int, total: int, row: dict[str, Any]) -> None:
        if args.rows_jsonl is not None:
            with args.rows_jsonl.open("a") as stream:
                stream.write(json.dumps({**row, "rate_hz": args.rate}, default=float) + "\n")
        print(f"[{done}/{total}] {row['case']} {row['current_speed']:.1f} m/s seed "
              f"{row['seed']}: {'captured' if row['captured'] else row['failure']} "
              f"({row['wall_time_s']:.1f} s)", file=sys.stderr, flush=True)

    rows = run_all(runs, workers=args.workers, progress=progress)
    wall = time.perf_counter() - start
    for row in rows:
        row["rate_hz"] = args.rate
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(rows, indent=1, default=float))
    print("\n".join(document_lines(rows, wall_time_s=wall, workers=args.workers)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
