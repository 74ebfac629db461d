"""Recovery Monte Carlo: run grid, Wilson interval, table and failure modes from rows."""

from __future__ import annotations

import math

import pytest
from scipy.stats import binomtest

from auv_control.recovery.monte_carlo import (
    angle_lines,
    document_lines,
    failure_modes,
    markdown_table,
    specs,
    wilson_interval,
)


def _row(case: str, current: float, seed: int, captured: bool, failure: str = "",
         attempts: int = 1) -> dict:
    return {"case": case, "current_speed": current, "seed": seed, "captured": captured,
            "attempts": attempts, "lateral_offset_m": 0.1 + 0.01 * seed,
            "heading_misalignment_deg": -1.0, "hoop_margin_s": 40.0, "failure": failure,
            "wall_time_s": 1.0}


@pytest.mark.parametrize(("k", "n"), [(48, 50), (50, 50), (0, 10), (7, 20)])
def test_wilson_interval_matches_scipy(k: int, n: int) -> None:
    ci = binomtest(k, n).proportion_ci(method="wilson")
    low, high = wilson_interval(k, n)
    assert low == pytest.approx(ci.low, abs=1e-4)
    assert high == pytest.approx(ci.high, abs=1e-4)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_specs_cover_the_grid() -> None:
    runs = specs(["recovery_a", "recovery_b"], [0.5, 1.0], 3, first_seed=10)
    assert len(runs) == 12
    assert {(r.case, r.current_speed) for r in runs} == {
        ("recovery_a", 0.5), ("recovery_b", 0.5), ("recovery_a", 1.0), ("recovery_b", 1.0)}
    assert sorted({r.seed for r in runs}) == [10, 11, 12]


def test_table_and_failure_modes() -> None:
    rows = [_row("recovery_a", 0.5, s, True) for s in range(9)]
    rows.append(_row("recovery_a", 0.5, 9, False, "outside the opening (0.31 m > 0.27 m)", 2))
    rows += [_row("recovery_b", 1.0, s, s % 2 == 0, "" if s % 2 == 0 else "hoop not deployed",
                  attempts=2) for s in range(4)]
    table = markdown_table(rows)
    assert table[2].startswith("| recovery_a | 0.5 | 10 | 9 | 90 % |")
    assert "| 0 | 0.140 | 1.0 | 40.0 |" in table[2]  # median lateral of seeds 0-8
    assert table[3].startswith("| recovery_b | 1.0 | 4 | 2 | 50 % |")
    assert "| 2 | " in table[3]  # both captures on the second attempt
    modes = failure_modes(rows)
    assert modes == ["- recovery_a at 0.5 m/s: outside the opening: 1",
                     "- recovery_b at 1.0 m/s: hoop not deployed: 2"]
    doc = document_lines(rows, wall_time_s=12.0, workers=2)
    assert doc[0].startswith("### Recovery capture rate")
    assert any("Wall time 12 s over 2" in line for line in doc)


def test_angle_lines_count_captures_per_bin_of_the_current_angle() -> None:
    angles = [16.0, 29.9, 30.0, 59.0, 60.0, 75.0, -20.0]
    captured = [True, False, True, True, False, False, True]
    rows = [{**_row("recovery_b", 1.0, k, c), "current_across_deg": a}
            for k, (a, c) in enumerate(zip(angles, captured, strict=True))]
    rows.append(_row("recovery_b", 1.0, 99, True))  # an old row without the angle: left out
    lines = angle_lines(rows)
    assert lines[0] == "| current (m/s) | 15-30 deg | 30-60 deg | 60-75 deg |"
    assert lines[2] == "| 1.0 | 2 of 3 | 2 of 2 | 0 of 2 |"
    assert "Captures by the current's angle" in "\n".join(document_lines(rows))


def test_seed_major_order_holds_the_same_runs_seed_by_seed() -> None:
    plain = specs(["recovery_a", "recovery_b"], [0.5, 1.0], 3)
    major = specs(["recovery_a", "recovery_b"], [0.5, 1.0], 3, seed_major=True)
    assert sorted(plain, key=repr) == sorted(major, key=repr)
    assert [r.seed for r in major] == [0] * 4 + [1] * 4 + [2] * 4
    # any prefix of whole seeds covers every case and current alike
    first = {(r.case, r.current_speed) for r in major[:4]}
    assert len(first) == 4


def test_command_line_appends_each_row_as_it_is_done(tmp_path, capsys) -> None:
    import json

    from auv_control.recovery.monte_carlo import main

    stream = tmp_path / "rows.jsonl"
    assert main(["--case", "recovery_b", "--current", "0.5", "--seeds", "1", "--workers", "1",
                 "--seed-major", "--rows-jsonl", str(stream)]) == 0
    rows = [json.loads(line) for line in stream.read_text().splitlines()]
    assert [(r["case"], r["current_speed"], r["seed"]) for r in rows] == [("recovery_b", 0.5, 0)]
    assert rows[0]["rate_hz"] == 20.0 and "current_across_deg" in rows[0]
    assert "| recovery_b | 0.5 | 1 |" in capsys.readouterr().out


def test_a_group_without_captures_has_no_medians() -> None:
    rows = [_row("recovery_c", 1.5, s, False, "no passage (ended in ascend)") for s in range(3)]
    assert markdown_table(rows)[2].endswith("| 0 | - | - | - |")
