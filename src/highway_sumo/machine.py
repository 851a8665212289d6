"""What a timing was measured on: the CPU model, its core count and torch's version (below every
layer: training, evaluation and the report all record it)."""

from __future__ import annotations

import importlib.metadata
import os
import platform

from highway_sumo.errors import ConfigError


def machine_description() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    # torch's version from its metadata: importing torch takes seconds that an evaluation need not wait
    return f"{cpu}, {os.cpu_count()} cores, torch {importlib.metadata.version('torch')}"


def torch_device(name: str):
    """``training.device`` as a torch device; a GPU asked for where torch finds none is a ConfigError."""
    import torch

    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    device = torch.device(name)
    if device.type == "cuda":
        if not torch.cuda.is_available():
            raise ConfigError(f"training.device: {name!r}, but torch finds no CUDA device here "
                              f"(torch {torch.__version__}); use cpu or auto")
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise ConfigError(f"training.device: {name!r}, but torch finds {torch.cuda.device_count()} CUDA device(s)")
    return device
