"""The libsumo session: the one SUMO simulation a process may hold.

libsumo runs SUMO inside this process and keeps one simulation per process, so a second session
is refused with a clear error: parallel environments need processes. Each episode is a
``libsumo.load`` of the same files (a few ms), which also closes the previous episode's FCD file.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from highway_sumo.config import EnvConfig
from highway_sumo.errors import SumoError
from highway_sumo.sim.network import ScenarioFiles

_active_session: "SumoSession | None" = None


def import_libsumo() -> ModuleType:
    try:
        import libsumo
    except ImportError as err:
        raise SumoError(
            f"libsumo cannot be imported ({err}); install the pinned SUMO packages: "
            "pip install libsumo==1.28.0 eclipse-sumo==1.28.0 (or pip install -e . here)"
        ) from None
    return libsumo


def sumo_arguments(config: EnvConfig, files: ScenarioFiles, seed: int, fcd_output: Path | None) -> list[str]:
    """SUMO's command line (without the program name) for one episode.

    Vehicles are placed exactly where the scenario says (insertion checks off; the spawn keeps
    them apart), never teleported, and a collision is any overlap of two vehicles; SUMO only
    reports it ("warn") and the environment ends the episode.
    """
    sim = config.simulation
    args = [
        "-n", str(files.net), "-r", str(files.routes),
        "--step-length", f"{sim.step_s:g}",
        "--lanechange.duration", f"{sim.lane_change_duration_s:g}",
        "--insertion-checks", "none",
        "--collision.action", "warn",
        "--collision.mingap-factor", "0",
        "--time-to-teleport", "-1",
        "--seed", str(seed),
        "--no-step-log", "true",
        "--no-warnings", "true",
        "--duration-log.disable", "true",
    ]
    if fcd_output is not None:
        fcd_output.parent.mkdir(parents=True, exist_ok=True)
        args += ["--fcd-output", str(fcd_output), "--fcd-output.acceleration", "true", "--precision", "6"]
    return args


class SumoSession:
    """Owns libsumo for this process from construction until :meth:`close`."""

    def __init__(self) -> None:
        global _active_session
        if _active_session is not None:
            raise SumoError(
                "libsumo runs one simulation per process and this process already has one: close the "
                "other environment first, or run environments in separate processes (torchrl ParallelEnv)"
            )
        self.traci = import_libsumo()
        self._started = False
        _active_session = self

    def load(self, arguments: list[str]) -> None:
        try:
            if self._started:
                self.traci.load(arguments)
            else:
                self.traci.start(["sumo", *arguments])
                self._started = True
        except self.traci.TraCIException as err:
            raise SumoError(f"SUMO refused the scenario: {err}") from None

    def close(self) -> None:
        global _active_session
        if _active_session is not self:
            return
        if self._started:
            self.traci.close()
            self._started = False
        _active_session = None
