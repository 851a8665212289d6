"""The cars a policy drives besides the ego (mixed autonomy), kept by the simulation.

Two front-ends drive them: env/parallel_env.py (the ring's agents, as PettingZoo's ParallelEnv) and
env/controlled_share.py (a share of a network's flows, from the rollout layer's episodes). Each sets a car's
target speed here; the traffic source drives the car toward it (the ring's model under the ego's lower level,
sim/ring_traffic.py; SUMO's speed command on a network, sim/flow_traffic.py), and the simulation notes, after
every simulation step, the collisions they were in.
"""

from __future__ import annotations


class ControlledCars:
    def __init__(self) -> None:
        self.targets: dict[str, float] = {}  # each controlled car's target speed
        self.collided: dict[str, tuple[str, str]] = {}  # the cars that collided this episode: (partner, type)
        self._changed: set[str] = set()  # targets set since the traffic source last took them

    def reset(self) -> None:
        """A new episode: no car is controlled until a front-end or the source says so."""
        self.targets, self.collided, self._changed = {}, {}, set()

    def set_target(self, vid: str, speed: float) -> None:
        self.targets[vid] = speed
        self._changed.add(vid)

    def release(self, vid: str) -> None:
        """``vid`` left the road: it is no longer driven."""
        self.targets.pop(vid, None)
        self._changed.discard(vid)

    def take_changed(self) -> list[str]:
        """The cars whose target was set since the last call, in the order first set (for a source that tells
        SUMO a speed only when it changes)."""
        changed = [vid for vid in self.targets if vid in self._changed]
        self._changed = set()
        return changed

    def note_collisions(self, simulation) -> None:
        """The controlled cars in the last step's collisions (``simulation``: TraCI's or libsumo's domain, which
        lists them until the next step)."""
        if simulation.getCollidingVehiclesNumber() == 0:
            return
        for c in simulation.getCollisions():
            for vid, partner in ((c.collider, c.victim), (c.victim, c.collider)):
                if vid in self.targets and vid not in self.collided:
                    self.collided[vid] = (partner, c.type)
