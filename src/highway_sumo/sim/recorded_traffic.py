"""Log-replay traffic: surrounding vehicles that follow a recorded FCD exactly (non-reactive).

Each replayed car is inserted where the recording has it at t = 0 and is then told, before every
simulation step, the speed it had after that step in the recording (SUMO's Euler update then
puts it where the recording has it) and, at the step its sideways motion began, the lane change
it made (the same ``lanechange.duration`` reproduces the lateral motion). SUMO's safety is off for
these cars, so they neither brake for nor make way for an ego that drives differently; collisions
with them are detected as usual. A car leaves when its recording ends.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.errors import ConfigError
from highway_sumo.sim.fcd import read_fcd
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.ego import LANE_CHANGE_MODE_NO_CHECKS, SPEED_MODE_NO_CHECKS
from highway_sumo.sim.sumo_files import EGO_ID
from highway_sumo.sim.scene import place_cars
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.traffic_plan import EgoStart, SpawnedVehicle
from highway_sumo.sim.view import SimulationView


@dataclass(frozen=True)
class RecordedVehicle:
    id: str
    speeds: np.ndarray  # speeds[k]: the speed at step k (k = 0: at insertion, t = 0)
    lane_change_starts: dict[int, int]  # step index -> lane offset (+1 left, -1 right)


@dataclass(frozen=True)
class Recording:
    ego: SpawnedVehicle | None
    vehicles: list[SpawnedVehicle]
    tracks: dict[str, RecordedVehicle]


@lru_cache(maxsize=4)
def load_recording(path: str, dt: float) -> Recording:
    fcd = read_fcd(path)
    steps = np.rint(fcd["time"].to_numpy() / dt).astype(int)
    if not np.allclose(steps * dt, fcd["time"].to_numpy(), atol=1e-6):
        raise ConfigError(f"traffic.replay_fcd {path}: its time steps are not multiples of simulation.step_s {dt}")
    fcd = fcd.assign(step=steps)
    spawned, ego, tracks = [], None, {}
    for vid, track in fcd.groupby("id", sort=False):
        track = track.sort_values("step")
        first = track.iloc[0]
        if int(first["step"]) != 0:
            continue  # only what was on the road at t = 0 is replayed (the scenario inserts nothing later)
        vehicle = SpawnedVehicle(vid, int(first["lane_index"]), float(first["pos"]), float(first["speed"]),
                                 float(first["speed"]), 0)
        if vid == EGO_ID:
            ego = vehicle
            continue
        y = track["y"].to_numpy()
        moving = np.abs(np.diff(y)) > 1e-9
        began = np.flatnonzero(moving & ~np.concatenate([[False], moving[:-1]]))  # sideways motion starts
        starts = {int(track["step"].iloc[i]): int(np.sign(y[i + 1] - y[i])) for i in began}
        tracks[vid] = RecordedVehicle(vid, track["speed"].to_numpy(dtype=float), starts)
        spawned.append(vehicle)
    if not spawned:
        raise ConfigError(f"traffic.replay_fcd {path}: no surrounding vehicle at t = 0 to replay")
    spawned.sort(key=lambda v: v.id)
    return Recording(ego, spawned, tracks)


class RecordedTraffic:
    """Drives the replayed cars of one episode from its :class:`Recording` (a traffic source of
    sim/traffic_source.py)."""

    source = "fcd"

    def __init__(self, config: EnvConfig, mobil: Mobil):
        sim = config.simulation
        self.recording = load_recording(str(Path(config.traffic.replay_fcd).resolve()), sim.step_s)
        self.lane_change_duration = sim.lane_change_duration_s

    def enter(self, sim: SimulationView, rng: np.random.Generator, ego: EgoStart) -> EgoStart:
        """The recorded cars; the ego starts as it did in the recording, where it was recorded."""
        place_cars(sim, self.recording.vehicles, self._added)
        recorded_ego = self.recording.ego
        return ego if recorded_ego is None else EgoStart(recorded_ego.lane, recorded_ego.position, recorded_ego.speed)

    @staticmethod
    def _added(vehicle, car: SpawnedVehicle) -> None:
        # Told every speed and lane change: never safe by itself.
        vehicle.setSpeedMode(car.id, SPEED_MODE_NO_CHECKS)
        vehicle.setLaneChangeMode(car.id, LANE_CHANGE_MODE_NO_CHECKS)

    def entered(self, sim: SimulationView, ego: EgoStart) -> EgoStart:
        return ego

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        self.apply(sim.traci, sim.step_index, set(sim.traci.vehicle.getIDList()))
        return snap

    def apply(self, traci, step: int, present: set[str]) -> list[str]:
        """Commands for the step ``step`` -> ``step + 1``; returns the cars whose recording ended."""
        ended = []
        for vid, track in self.recording.tracks.items():
            if vid not in present:
                continue
            k = step + 1
            if k >= len(track.speeds):
                ended.append(vid)
                continue
            traci.vehicle.setSpeed(vid, float(track.speeds[k]))
            offset = track.lane_change_starts.get(step)
            if offset:
                traci.vehicle.changeLane(vid, traci.vehicle.getLaneIndex(vid) + offset, self.lane_change_duration)
        for vid in ended:
            traci.vehicle.remove(vid)
        return ended
