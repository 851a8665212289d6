"""The SUMO session: libsumo in this process (one per process), or a SUMO program over TraCI.

Each episode is a ``load`` of the same files (a few ms with libsumo), which also closes the
previous episode's FCD file.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import subprocess
import warnings
from pathlib import Path
from types import ModuleType
from typing import Any

import sumolib
from sumolib.miscutils import getFreeSocketPort

from highway_sumo.config import EnvConfig
from highway_sumo.errors import SumoError
from highway_sumo.sim.road.kind import road_kind
from highway_sumo.sim.sumo_files import ScenarioFiles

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


def fast_calls(domain: Any, *names: str) -> tuple[Any, ...]:
    """``domain``'s functions ``names`` (``vehicle``'s "getSpeed", ...) for the loops that call them at every
    step: libsumo's own C functions where ``domain`` is libsumo's, whose Python wrappers add a frame to each
    call (a third of a read's time), else the domain's methods as they are (TraCI)."""
    if isinstance(domain, type) and domain.__module__ == "libsumo.libsumo":
        import libsumo._libsumo as c_functions

        return tuple(getattr(c_functions, f"{domain.__name__}_{name}") for name in names)
    return tuple(getattr(domain, name) for name in names)


class FastCalls:
    """:func:`fast_calls`, looked up once per domain (a new TraCI connection brings a new one)."""

    def __init__(self) -> None:
        self._domain: Any = None
        self._calls: dict[tuple[str, ...], tuple[Any, ...]] = {}

    def __call__(self, domain: Any, *names: str) -> tuple[Any, ...]:
        if domain is not self._domain:
            self._domain, self._calls = domain, {}
        calls = self._calls.get(names)
        if calls is None:
            calls = self._calls[names] = fast_calls(domain, *names)
        return calls


# the FCD's default attributes (sim/fcd.py reads them) and the emissions device's fuel and CO2
FCD_EMISSION_ATTRIBUTES = "x,y,angle,type,speed,pos,lane,slope,acceleration,fuel,CO2"


def sumo_arguments(config: EnvConfig, files: ScenarioFiles, seed: int, fcd_output: Path | None,
                   ssm_output: Path | None = None) -> list[str]:
    """SUMO's command line (without the program name) for one episode.

    Vehicles are placed exactly where the scenario says (on the straight road insertion checks off;
    the spawn keeps them apart), never teleported, and a collision is any overlap of two vehicles; SUMO only
    reports it ("warn") and the environment ends the episode.
    """
    sim = config.simulation
    args = [
        "-n", str(files.net), "-r", files.route_files,
        "--step-length", f"{sim.step_s:g}",
        "--lanechange.duration", f"{sim.lane_change_duration_s:g}",
        *road_kind(config.road).insertion_args,  # placed cars as they are told, flows where SUMO finds room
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
        if config.sumo.fcd_emissions:  # SUMO's emissions device on every car, its fuel and CO2 in the FCD
            args += ["--device.emissions.probability", "1", "--fcd-output.attributes", FCD_EMISSION_ATTRIBUTES]
    if ssm_output is not None:  # SUMO's own surrogate safety measures of the ego's conflicts
        ssm_output.parent.mkdir(parents=True, exist_ok=True)
        ttc, drac, pet = config.sumo.ssm_thresholds
        args += ["--device.ssm.explicit", "ego", "--device.ssm.file", str(ssm_output),
                 "--device.ssm.measures", "TTC DRAC PET", "--device.ssm.thresholds", f"{ttc:g} {drac:g} {pet:g}"]
    return args


def display_available() -> bool:
    """Whether sumo-gui can open a window here."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or os.name == "nt"


def _traci_module() -> ModuleType:
    import traci  # the pure-Python client, pinned with libsumo (same version, same API)

    return traci


class SumoSession:
    """One SUMO simulation, from construction until :meth:`close`.

    ``libsumo`` (the default) runs SUMO inside this process: fastest, but one simulation per
    process. ``traci`` starts a SUMO program per session and talks to it over a socket (each
    session its own free port), so any number live in one process: check_env, SyncVectorEnv,
    Stable-Baselines3's DummyVecEnv and sumo-gui need it. It is the same SUMO behind the same
    API, so a seed gives the same episode bit for bit on either backend. A second libsumo session
    in one process falls back to TraCI with a warning rather than failing. SUMO starts at the
    first :meth:`load` (the env's first reset), not at construction.
    """

    def __init__(self, backend: str = "libsumo", gui: bool = False) -> None:
        global _active_session
        if gui and backend == "libsumo":
            backend = "traci"  # sumo-gui is a program of its own: only TraCI drives it
        if backend == "libsumo" and _active_session is not None:
            warnings.warn("libsumo already runs this process's one simulation; this environment uses "
                          "sumo.backend: traci instead (a SUMO process of its own, slower per step)",
                          stacklevel=3)
            backend = "traci"
        self.backend = backend
        self.gui = gui
        self._started = False
        if backend == "libsumo":
            self._module = import_libsumo()
            self.traci: Any = self._module
            _active_session = self
        else:
            self._module = _traci_module()
            self.traci = None  # the connection, from the first load on
        fatal = getattr(self._module, "FatalTraCIError", None)  # traci's "SUMO is gone"; libsumo has none
        self._errors = (self._module.TraCIException, *([fatal] if fatal else []))

    def _program(self) -> str:
        name = "sumo-gui" if self.gui else "sumo"
        if self.gui and not display_available():
            raise SumoError("render_mode='human' opens sumo-gui, which needs a display (DISPLAY is not set); "
                            "use render_mode='rgb_array' for frames without one")
        binary = sumolib.checkBinary(name)
        if shutil.which(binary) is None:
            raise SumoError(f"the SUMO program {name!r} was not found (looked in SUMO_HOME/bin and PATH); "
                            "install the pinned eclipse-sumo==1.28.0 (pip install -e . here)")
        return binary

    def _start_program(self, arguments: list[str]) -> Any:
        """SUMO as a program on a free port, and a TraCI connection to it. traci.start would poll the
        port once a second; polling every 10 ms (quietly: traci prints each retry) starts it in ~0.1 s."""
        port = getFreeSocketPort()
        extra = ["--start", "--quit-on-end"] if self.gui else []
        process = subprocess.Popen([self._program(), "--remote-port", str(port), *arguments, *extra],
                                   stdout=subprocess.DEVNULL)
        with contextlib.redirect_stdout(io.StringIO()):
            return self._module.connect(port, numRetries=1000, proc=process, waitBetweenRetries=0.01)

    def load(self, arguments: list[str]) -> None:
        try:
            if self._started:
                self.traci.load(arguments)
                if self.backend == "traci":
                    # SUMO answers a load before it has closed the last episode's output files; one more
                    # command's answer comes after the reload, so the files are whole once it returns
                    self.traci.simulation.getTime()
            elif self.backend == "libsumo":
                self.traci.start(["sumo", *arguments])
                self._started = True
            else:
                self.traci = self._start_program(arguments)
                self._started = True
        except self._errors as err:
            if self.backend == "traci" and self._started:
                self.close()  # a refused load ends the SUMO program; the next reset starts a new one
            raise SumoError(f"SUMO refused the scenario: {err}") from None

    def close(self) -> None:
        global _active_session
        if self.backend == "traci":
            if self._started:
                try:
                    self.traci.close()
                except self._errors:
                    pass  # the SUMO program is already gone
                self._started = False
                self.traci = None
            return
        if _active_session is not self:
            return
        if self._started:
            self.traci.close()
            self._started = False
        _active_session = None
