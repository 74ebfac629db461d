"""The recovery results: capture rates of the offline Monte Carlo, for ``docs/results.md``.

The shipped campaign ``recovery_capture`` (every case and current, each run the
recovery Monte Carlo's) through ``auv-campaign``, with :data:`SEEDS` seeds per
case and current (the 50-seed table is in ``docs/recovery.md``), over two
worker processes.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from auv_bringup_scripts.campaign.cli import run_spec
from auv_bringup_scripts.campaign.rows import STATUS_OK
from auv_control.recovery import monte_carlo

#: The shipped spec of the capture rates.
SPEC = "recovery_capture"
#: Seeds per case and current speed here (the documented table has 50).
SEEDS = 10
WORKERS = 2


def recovery(work: Path, seeds: int = SEEDS, workers: int = WORKERS) -> dict[str, Any]:
    """The rows of every case and current speed (finished runs), and the wall time."""
    started = time.monotonic()
    result = run_spec(SPEC, out=work / "campaigns" / f"{SPEC}-{seeds}-seeds", workers=workers,
                      progress=False, settings={"seed": list(range(seeds))})
    rows = [row for row in result.rows if row["status"] == STATUS_OK]
    return {"rows": rows, "wall_time_s": time.monotonic() - started, "workers": workers,
            "failed": result.failed}


def document_lines(s: dict[str, Any]) -> list[str]:
    """The recovery section of ``docs/results.md``."""
    lines = ["## Recovery (the AUVDH recovers vectored8 in its hoop)", "",
             "`auv-bringup recovery_c --record runs/r1 --report` runs the mission in the graph "
             "(docs/recovery.md). The capture rate below is the shipped campaign "
             "`recovery_capture` (`auv-campaign recovery_capture --set seed=[0,...]`, each run "
             f"the offline Monte Carlo's) with {SEEDS} seeds per case and current; "
             "docs/recovery.md has the 50-seed table.", ""]
    if s.get("failed"):
        lines += [f"{s['failed']} run(s) raised; they are left out of the table.", ""]
    return lines + monte_carlo.document_lines(s["rows"], wall_time_s=s["wall_time_s"],
                                              workers=s["workers"])
