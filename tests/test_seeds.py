"""The seed rules: training seeds of every allowed run lie below the test seeds, and are invertible."""

import pytest

from highway_sumo.errors import ConfigError
from highway_sumo.seeds import (
    MAX_RUN_SEED, TEST_SEED_BASE, VALIDATION_SEED_BASE, held_out_seeds, training_episode_index, training_seed,
    validation_seeds,
)


def test_training_seeds_never_reach_the_test_seeds():
    last = training_seed(MAX_RUN_SEED - 1, worker=3, workers=4, episode_index=249_999)
    assert last < TEST_SEED_BASE


@pytest.mark.parametrize("run_seed, worker, workers, k", [(0, 0, 1, 0), (2, 1, 2, 17), (999, 3, 4, 1234)])
def test_training_episode_index_inverts_training_seed(run_seed, worker, workers, k):
    assert training_episode_index(run_seed, workers, training_seed(run_seed, worker, workers, k)) == k


def test_held_out_seeds_refuse_a_training_seed():
    assert list(held_out_seeds(3)) == [TEST_SEED_BASE, TEST_SEED_BASE + 1, TEST_SEED_BASE + 2]
    assert held_out_seeds(0, [TEST_SEED_BASE + 7]) == [TEST_SEED_BASE + 7]
    with pytest.raises(ConfigError, match="lies in the training range"):
        held_out_seeds(1, [5])


def test_validation_seeds_are_neither_training_nor_test_seeds():
    seeds = validation_seeds(100)
    assert seeds[0] == VALIDATION_SEED_BASE and seeds[0] > held_out_seeds(1000)[-1]
    assert seeds[0] > training_seed(MAX_RUN_SEED - 1, worker=3, workers=4, episode_index=249_999)
    with pytest.raises(ConfigError, match="lies in the validation range"):
        held_out_seeds(1, [seeds[7]])


def test_confirmatory_seeds_need_the_flag_and_stay_apart():
    from highway_sumo.seeds import CONFIRMATORY_SEED_BASE, CONFIRMATORY_SEEDS

    assert list(held_out_seeds(2, confirmatory=True)) == [CONFIRMATORY_SEED_BASE, CONFIRMATORY_SEED_BASE + 1]
    assert held_out_seeds(1000)[-1] < CONFIRMATORY_SEED_BASE < CONFIRMATORY_SEED_BASE + CONFIRMATORY_SEEDS \
        <= VALIDATION_SEED_BASE
    with pytest.raises(ConfigError, match=r"confirmatory range.*pass confirmatory \(--confirmatory\)"):
        held_out_seeds(1, [CONFIRMATORY_SEED_BASE + 3])
    with pytest.raises(ConfigError, match="outside the confirmatory range"):
        held_out_seeds(1, [TEST_SEED_BASE], confirmatory=True)


def test_scenario_sample_ranges_never_meet():
    """Development samples [0, 1.25e9), confirmatory [1.25e9, 1.25e9 + MAX_SAMPLES], training 3e9 + seed."""
    from highway_sumo.evaluation.scenarios import MAX_SAMPLES
    from highway_sumo.seeds import CONFIRMATORY_SAMPLE_BASE, TRAINING_SAMPLE_BASE

    assert CONFIRMATORY_SAMPLE_BASE + MAX_SAMPLES < TRAINING_SAMPLE_BASE + training_seed(0, 0, 1, 0)
