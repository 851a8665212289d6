"""The files SUMO writes for each episode (FCD, and SSM where asked), named per episode and never left cut.

``fcd_output`` (and ``sumo.ssm_output``) may hold ``{episode}`` (1, 2, ...) and ``{seed}`` (the reset seed,
or "none"); without them each episode overwrites the file. SUMO writes an episode's FCD into a hidden
partial file beside its final name; SUMO closes it at the next load or at close, and only a whole file
is then given its name, so a kill or a full disk never leaves a cut file under the name a reader trusts.
"""

from __future__ import annotations

import os
from pathlib import Path

from highway_sumo.errors import SumoError
from highway_sumo.sim.fcd import looks_whole


def partial_name(final: Path) -> Path:
    """The hidden file SUMO writes ``final`` into until the episode is whole."""
    return final.with_name(f".{final.stem}.partial{final.suffix}")


def remove_partials(folder: Path, stem: str = "*") -> list[Path]:
    """The partial files of episodes that never finished in ``folder`` (a killed run's), removed."""
    stale = sorted(Path(folder).glob(f".{stem}.partial.*"))
    for path in stale:
        path.unlink(missing_ok=True)
    return stale


class EpisodeFiles:
    def __init__(self, fcd_output: str | Path | None, ssm_output: str | Path | None):
        self.fcd_output, self.ssm_output = fcd_output, ssm_output
        self._open: tuple[Path, Path] | None = None  # SUMO's FCD file of this episode, and its name when whole
        self._pending: tuple[Path, Path] | None = None  # the next episode's, until SUMO has loaded it

    @staticmethod
    def path(template: str | Path | None, episode: int, seed: int | None) -> Path | None:
        if template is None:
            return None
        return Path(str(template).format(episode=episode, seed="none" if seed is None else seed))

    def begin(self, episode: int, seed: int | None) -> tuple[Path | None, Path | None]:
        """Where SUMO writes episode ``episode``'s FCD (its partial file; None: no FCD) and SSM output."""
        final = self.path(self.fcd_output, episode, seed)
        partial = None if final is None else partial_name(final)
        self._pending = None if final is None else (partial, final)
        return partial, self.path(self.ssm_output, episode, seed)

    def loaded(self) -> None:
        """SUMO loaded the episode :meth:`begin` named, closing the one before's file: name that one."""
        before, self._open = self._open, self._pending
        self._finish(before)

    def close(self) -> None:
        """SUMO closed: name the last episode's file."""
        files, self._open = self._open, None
        self._finish(files)

    @staticmethod
    def _finish(files: tuple[Path, Path] | None) -> None:
        if files is None:
            return
        partial, final = files
        if looks_whole(partial):
            os.replace(partial, final)
            return
        partial.unlink(missing_ok=True)
        raise SumoError(f"the FCD file {final} could not be written whole (a full disk?); it was removed")
