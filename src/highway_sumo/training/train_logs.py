"""torchrl's loggers beside ``metrics.csv``: each episode's scalars, for the tools people watch
training with (``training.loggers``: ``csv`` by default, ``tensorboard`` and ``wandb`` when
installed). ``metrics.csv`` stays the record the study and the report read.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any, Sequence

from highway_sumo.errors import ConfigError
from highway_sumo.files import WriteError

SCALARS = ("return", "normalised_return", "mean_speed", "distance", "collision", "lane_changes", "steps",
           "epsilon", "mean_abs_td_error", "mean_loss")
_PACKAGE = {"tensorboard": "tensorboard", "wandb": "wandb"}


class TrainingLoggers:
    def __init__(self, kinds: Sequence[str], log_dir: Path, name: str):
        for kind in kinds:
            package = _PACKAGE.get(kind)
            if package and importlib.util.find_spec(package) is None:
                raise ConfigError(f"training.loggers: {kind} needs the {package} package (pip install {package})")
        from torchrl.record.loggers import get_logger

        self.log_dir = log_dir
        self.loggers = [get_logger(kind, logger_name=str(log_dir), experiment_name=name) for kind in kinds]

    def log(self, row: dict[str, Any], episode: int) -> None:
        try:
            for logger in self.loggers:
                for key in SCALARS:
                    value = row.get(key)
                    if value is not None and value == value:  # no NaN: an episode before the first update
                        logger.log_scalar(key, float(value), step=episode)
        except OSError as err:  # a full disk: one line, and no second traceback when Python exits
            self._close_files()
            raise WriteError(f"cannot write the training logs in {self.log_dir}: {err.strerror or err}") from None

    def _close_files(self) -> None:
        """Close the CSV logger's open files now: at exit their unwritten buffers would fail again."""
        for logger in self.loggers:
            for handle in getattr(getattr(logger, "experiment", None), "files", {}).values():
                try:
                    handle.close()
                except OSError:
                    pass
