"""What a timing was measured on: the CPU model, its core count and torch's version (below every
layer: training, evaluation and the report all record it)."""

from __future__ import annotations

import os
import platform


def machine_description() -> str:
    import torch

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} cores, torch {torch.__version__}"
