"""A policy over many seeds or critical-scenario samples, here or in ``workers`` processes, in order.

An episode is a function of its seed and a sample of its index, so the seeds (samples) are cut into
chunks (pool.py), each chunk is driven in one simulation of a worker, and the results come back in the
order given: the tables are the same with any number of workers. A worker makes its policy itself from
``make_policy``, a picklable callable (a module-level function, or a ``functools.partial`` of one) that
returns ``policy(obs, info) -> action``; ``act``, the policy already made here, drives with one worker.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Sequence

from tqdm import tqdm

from highway_sumo.config import EnvConfig, make_config
from highway_sumo.env.actions import Policy
from highway_sumo.env.scenarios import ConcreteScenario
from highway_sumo.rollout.episode import drive
from highway_sumo.rollout.pool import check_workers, map_chunked, on_cluster
from highway_sumo.rollout.samples import competent_baseline, play_sample

MakePolicy = Callable[[], Policy]


def _config(config_json: dict | None) -> EnvConfig | None:
    return None if config_json is None else make_config(config_json, source="the rollout's scenario")


def _share_policy(make_policy: MakePolicy, config: EnvConfig | None) -> Policy | None:
    """The policy's own instance for the cars of ``traffic.controlled_share`` (None: no share)."""
    return make_policy() if config is not None and config.traffic.controlled_share else None


def _episode_chunk(make_policy: MakePolicy, config_json: dict, overrides: dict, fcd: str | None,
                   measure_safety: bool, seeds: list[int]) -> list[tuple[dict, list[dict]]]:
    config = _config(config_json)
    return list(drive(config, make_policy(), seeds, fcd, overrides, _share_policy(make_policy, config),
                      measure_safety=measure_safety))


def episodes(make_policy: MakePolicy, env_config: EnvConfig, overrides: dict, seeds: Sequence[int],
             fcd: Path | None, workers: int, bar: tqdm, act: Policy | None = None,
             measure_safety: bool = False) -> list[tuple[dict, list[dict]]]:
    """Every episode of ``seeds``, in order: each one's summary and the infos of its steps (with
    ``measure_safety``, the last one's ``safety`` record: what a benchmark task's judge reads)."""
    seeds = list(seeds)
    if check_workers(workers) == 1 and act is not None and not on_cluster():
        out = []
        for played in drive(env_config, act, seeds, fcd, overrides, _share_policy(make_policy, env_config),
                            measure_safety=measure_safety):
            out.append(played)
            bar.set_postfix(collisions=sum(summary["collision"] for summary, _ in out), refresh=False)
            bar.update()
        return out
    return map_chunked(_episode_chunk, seeds, workers, bar, make_policy, env_config.model_dump(mode="json"),
                       overrides, None if fcd is None else str(fcd), measure_safety)


def _baseline_chunk(competent: dict | None, concretes: list[ConcreteScenario]) -> list[dict]:
    return [competent_baseline(c, competent) for c in concretes]


def competent_baselines(concretes: Sequence[ConcreteScenario], workers: int, bar: tqdm,
                        competent: dict | None = None) -> list[dict]:
    """The calibrated competent driver's measures on each of ``concretes``, in order (samples.py);
    ``competent``: overrides of its ``competent_driver`` keys."""
    return map_chunked(_baseline_chunk, concretes, workers, bar, competent)


def _play(act: Policy, base: EnvConfig | None, overrides: dict, pairs: list[tuple[ConcreteScenario, dict]],
          fcd_folder: str | None) -> list[dict]:
    rows = []
    for concrete, baseline in pairs:
        fcd = None if fcd_folder is None else Path(fcd_folder) / f"{concrete.label}.xml"
        row = play_sample(act, concrete, base, overrides, fcd, baseline)
        if fcd is not None and row["passed"]:
            fcd.unlink(missing_ok=True)  # only a failed sample's FCD is kept, to be replayed
        rows.append({**row, "fcd": "" if fcd is None or row["passed"] else str(fcd)})
    return rows


def _sample_chunk(make_policy: MakePolicy, base_json: dict | None, overrides: dict, fcd_folder: str | None,
                  pairs: list[tuple[ConcreteScenario, dict]]) -> list[dict]:
    return _play(make_policy(), _config(base_json), overrides, pairs, fcd_folder)


def samples(make_policy: MakePolicy, concretes: Sequence[ConcreteScenario], base: EnvConfig | None,
            overrides: dict, baselines: Sequence[dict], fcd_folder: Path | None, workers: int, bar: tqdm,
            act: Policy | None = None) -> list[dict]:
    """Each of ``concretes`` played and judged against its competent ``baselines`` (``base``: the policy's
    scenario, None for a fixed policy), its row in order; a failed sample's FCD is kept in ``fcd_folder``."""
    pairs = list(zip(concretes, baselines))
    folder = None if fcd_folder is None else str(fcd_folder)
    if check_workers(workers) == 1 and act is not None and not on_cluster():
        rows = []
        for pair in pairs:
            rows += _play(act, base, overrides, [pair], folder)
            bar.update()
        return rows
    base_json = None if base is None else base.model_dump(mode="json")
    return map_chunked(_sample_chunk, pairs, workers, bar, make_policy, base_json, overrides, folder)
