"""The rows of metrics.csv: each finished training episode, accumulated from the collected batches.

A row holds the episode's numeric metrics (env/metrics.py: summed over its steps, or its last step's), its
meta-action counts and the mean TD error and loss of the updates its frames shared (training/train.py).
"""

from __future__ import annotations

import numpy as np

from highway_sumo.env.actions import N_ACTIONS, MetaAction
from highway_sumo.env.metrics import CAST, NUMERIC

ACTION_COLUMNS = [f"n_{a.name.lower()}" for a in MetaAction]
# an episode's numeric metrics (env/metrics.py) by the tensordict key they are read from ("return": the reward)
TRACKED = {m.name: (m.info or "reward") for m in NUMERIC if m.aggregation != "count"}
SUMMED = tuple(m for m in NUMERIC if m.aggregation == "sum")  # over the episode's steps
LAST = tuple(m for m in NUMERIC if m.aggregation == "last")  # the episode's last step's
METRIC_COLUMNS = [
    "episode", "worker", "seed", "frames", *[m.name for m in NUMERIC], *ACTION_COLUMNS, "mean_abs_td_error",
    "mean_loss", "epsilon", "wall_time_s",
]


class EpisodeTracker:
    """Accumulates each worker's (or agent's) running episode from collected batches and emits finished
    ones: worker by worker, or with agents (``by_time``) in the order they ended, agent by agent."""

    def __init__(self, workers: int, by_time: bool = False):
        self._fresh = [self._empty() for _ in range(workers)]
        self.by_time = by_time

    @staticmethod
    def _empty() -> dict:
        sums = {m.name: CAST[m.dtype](0) for m in SUMMED}
        return {"steps": 0, **sums, "actions": np.zeros(N_ACTIONS, dtype=np.int64), "td": [], "loss": []}

    def consume(self, batch, mean_abs_td: float | None, mean_loss: float | None) -> list[dict]:
        nxt = batch["next"]
        arrays = {key: nxt[key].numpy() for key in TRACKED.values() if key != "reward"}
        arrays.update(action=batch["action"].numpy(), reward=nxt["reward"].squeeze(-1).numpy(),
                      done=nxt["done"].squeeze(-1).numpy(), seed=nxt["seed"].numpy())
        finished = []
        workers, steps = arrays["done"].shape
        for w in range(workers):
            ep = self._fresh[w]
            for t in range(steps):
                if mean_abs_td is not None and (t == 0 or ep["steps"] == 0):
                    # every episode with frames in this batch shares the batch's updates
                    ep["td"].append(mean_abs_td)
                    ep["loss"].append(mean_loss)
                ep["steps"] += 1
                for m in SUMMED:
                    ep[m.name] += CAST[m.dtype](arrays[TRACKED[m.name]][w, t])
                ep["actions"][int(arrays["action"][w, t])] += 1
                if arrays["done"][w, t]:
                    seed = int(arrays["seed"][w, t])
                    finished.append({
                        "_t": t, "worker": w, "seed": seed, **{m.name: ep[m.name] for m in SUMMED},
                        "steps": ep["steps"],
                        **{m.name: CAST[m.dtype](arrays[TRACKED[m.name]][w, t]) for m in LAST},
                        **{c: int(n) for c, n in zip(ACTION_COLUMNS, ep["actions"])},
                        "mean_abs_td_error": float(np.mean(ep["td"])) if ep["td"] else float("nan"),
                        "mean_loss": float(np.mean(ep["loss"])) if ep["loss"] else float("nan"),
                    })
                    ep = self._fresh[w] = self._empty()
        if self.by_time:  # the agents of one simulation end together: their rows side by side
            finished.sort(key=lambda row: (row["_t"], row["worker"]))
        for row in finished:
            del row["_t"]
        return finished
