"""Every seed rule in one place: which reset seeds training uses, and which evaluation uses.

Training run s, worker w of W, plays the reset seeds s * 1e6 + w, + W, + 2W, ...; evaluation plays
seeds >= 1e9. Training seeds of every allowed run seed stay below 1e9, so the held-out test
episodes are disjoint from every training episode by construction, and the reference model and
every trained policy see the same test seeds, hence the very same initial traffic. Model selection
(training.validation) plays the validation seeds 1.5e9 + k, which no test may use.

The test seeds from 1e9 have been looked at by many policies and selection rules: they are
development seeds. The confirmatory seeds 1.25e9 + k are for a frozen headline configuration
only: ``evaluate`` refuses them unless asked with ``--confirmatory``, which records the run in a
ledger (evaluation/ledger.py). Critical-scenario samples have indices of their own (below).
"""

from __future__ import annotations

from typing import Sequence

from highway_sumo.errors import ArgumentError

TEST_SEED_BASE = 1_000_000_000  # evaluation seeds start here
TRAIN_SEEDS_PER_RUN = 1_000_000  # training episode seeds of run seed s: s * 1e6 + k
MAX_RUN_SEED = TEST_SEED_BASE // TRAIN_SEEDS_PER_RUN  # training.seed must stay below this
VALIDATION_SEED_BASE = 1_500_000_000  # model selection's seeds: [base, base + VALIDATION_SEEDS)
VALIDATION_SEEDS = 1_000_000
CONFIRMATORY_SEED_BASE = 1_250_000_000  # held-out seeds for a frozen configuration only, each use in the ledger
CONFIRMATORY_SEEDS = 1_000_000
# Critical-scenario sample indices (env/scenarios.py): development samples from 0, confirmatory ones
# from 1.25e9, model selection's from 2e9, and a training episode of reset seed s, where the scenario
# mix makes it a scenario, plays sample 3e9 + s: the four never meet.
CONFIRMATORY_SAMPLE_BASE = 1_250_000_000
VALIDATION_SAMPLE_BASE = 2_000_000_000
TRAINING_SAMPLE_BASE = 3_000_000_000
# A sample's own reset seed (SUMO's seed, mixed_speeds' traffic draw): 2e9 + its index, beyond every
# test and validation seed above (a training-mix sample plays its training episode's seed instead).
SCENARIO_RESET_SEED_BASE = 2_000_000_000


def training_seed(run_seed: int, worker: int, workers: int, episode_index: int) -> int:
    """The reset seed of ``worker``'s ``episode_index``-th episode (from 0) in training run ``run_seed``."""
    return run_seed * TRAIN_SEEDS_PER_RUN + worker + episode_index * workers


def training_episode_index(run_seed: int, workers: int, seed: int) -> int:
    """The inverse of training_seed: which episode of its worker a training seed is."""
    return (seed - run_seed * TRAIN_SEEDS_PER_RUN) // workers


def held_out_seeds(episodes: int, seeds: Sequence[int] | None = None, confirmatory: bool = False) -> Sequence[int]:
    """The first ``episodes`` test seeds (with ``confirmatory``, of the confirmatory range), or ``seeds``
    checked to lie outside the training and validation ranges (and inside or outside the confirmatory
    one, as ``confirmatory`` says)."""
    if seeds is None:
        base, room = ((CONFIRMATORY_SEED_BASE, CONFIRMATORY_SEEDS) if confirmatory
                      else (TEST_SEED_BASE, CONFIRMATORY_SEED_BASE - TEST_SEED_BASE))
        if episodes > room:
            raise ArgumentError("episodes", episodes, f"the {'confirmatory' if confirmatory else 'test'} seed range "
                                f"holds {room} episodes")
        return range(base, base + episodes)  # lazily: a large count costs no memory before its episodes run
    if len(set(seeds)) != len(seeds):
        twice = next(s for s in seeds if list(seeds).count(s) > 1)
        raise ArgumentError("seeds", twice, "given twice: each test episode counts once")
    in_confirmatory = [CONFIRMATORY_SEED_BASE <= s < CONFIRMATORY_SEED_BASE + CONFIRMATORY_SEEDS for s in seeds]
    if confirmatory and not all(in_confirmatory):
        bad = seeds[in_confirmatory.index(False)]
        raise ArgumentError("seeds", bad, f"lies outside the confirmatory range [{CONFIRMATORY_SEED_BASE}, "
                            f"{CONFIRMATORY_SEED_BASE + CONFIRMATORY_SEEDS})")
    if not confirmatory and any(in_confirmatory):
        bad = seeds[in_confirmatory.index(True)]
        raise ArgumentError("seeds", bad, f"lies in the confirmatory range [{CONFIRMATORY_SEED_BASE}, "
                            f"{CONFIRMATORY_SEED_BASE + CONFIRMATORY_SEEDS}), kept for a frozen configuration: "
                            "pass confirmatory (--confirmatory), which records the evaluation in the ledger")
    bad = [s for s in seeds if s < TEST_SEED_BASE]
    if bad:
        raise ArgumentError("seeds", bad[0], f"lies in the training range: test seeds must be >= {TEST_SEED_BASE}")
    bad = [s for s in seeds if VALIDATION_SEED_BASE <= s < VALIDATION_SEED_BASE + VALIDATION_SEEDS]
    if bad:
        raise ArgumentError("seeds", bad[0], f"lies in the validation range [{VALIDATION_SEED_BASE}, "
                            f"{VALIDATION_SEED_BASE + VALIDATION_SEEDS}) that model selection uses: a test seed "
                            "must not have chosen the model")
    return list(seeds)


def validation_seeds(episodes: int) -> list[int]:
    """The first ``episodes`` validation seeds (training.validation), the same for every run."""
    return [VALIDATION_SEED_BASE + k for k in range(episodes)]
