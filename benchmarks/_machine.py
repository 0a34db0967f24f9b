"""What the benchmarks say about the machine they ran on (shared by several scripts, not a benchmark)."""

from __future__ import annotations

import os


def load_average() -> str:
    """``load average 1.48 2.00 2.15 on 2 CPUs`` (the CPU count alone where the system has no load average)."""
    try:
        one, five, fifteen = os.getloadavg()
        return f"load average {one:.2f} {five:.2f} {fifteen:.2f} on {os.cpu_count()} CPUs"
    except OSError:
        return f"{os.cpu_count()} CPUs"
