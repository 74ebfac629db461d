"""The benchmark scripts the results document quotes, run as they are."""

from __future__ import annotations

import subprocess
import sys

from auv_bringup_scripts.reproduce.progress import log

#: ``(title, argv)`` of each benchmark.
BENCHMARKS = (
    ("Fossen model", [sys.executable, "-m", "auv_dynamics.bench", "--number", "2000",
                      "--repeat", "3"]),
    ("Thruster allocation", [sys.executable, "-m", "auv_thrusters.bench"]),
    ("Tether solver vs surrogate", [sys.executable, "-m", "auv_tether.bench"]),
    ("Node graph (lockstep real-time factor, real-time jitter)",
     [sys.executable, "-m", "auv_bringup_scripts.bench_graph"]),
    ("Batch simulation against the serial runner (10 s runs, CPU time)",
     [sys.executable, "-m", "auv_control.bench_batch"]),
)
#: Seconds a benchmark may take.
TIMEOUT_S = 900


def run_benchmarks() -> list[tuple[str, str]]:
    """Run the benchmark scripts and keep what they print."""
    out = []
    for title, argv in BENCHMARKS:
        log(f"benchmark: {' '.join(argv[1:])}")
        try:
            proc = subprocess.run(argv, capture_output=True, text=True, timeout=TIMEOUT_S)
            text = proc.stdout.strip() or proc.stderr.strip()[-1500:]
            if proc.returncode != 0:
                text = f"(exit {proc.returncode})\n{text}\n{proc.stderr.strip()[-1500:]}"
        except subprocess.TimeoutExpired:
            text = f"(timed out after {TIMEOUT_S} s)"
        out.append((title, text))
    return out
