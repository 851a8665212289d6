"""Hold a driver to a bar in your own pytest suite: the critical scenarios of highway-sumo.

    pytest examples/test_my_driver.py

``check_policy`` drives the policy (a run folder, or a fixed policy: reference, competent, ...) through
samples of the named scenarios and raises an AssertionError listing every failed sample and why,
where the policy passes a scenario less often than the bar. Samples are exact replays: the same
index gives the same scenario, so a failure reproduces with ``highway-sumo scenarios``.
"""

from pathlib import Path

import pytest

from highway_sumo.evaluation.scenarios import check_policy

MODEL = Path(__file__).resolve().parents[1] / "models" / "best"  # your run folder here


def test_the_reference_passes_every_sample_of_a_braking_leader():
    check_policy("reference", ["decelerating_leader"], samples=2, min_pass_rate=1.0)


def test_the_shipped_learned_driver_is_caught_weaving():
    """``models/best`` (learned tactics, no safety layer) changes lanes 6 to 15 times in a 20 s sample: held
    to the reference's bar it fails, and the message names each sample and why. Point MODEL at your own
    run and drop the ``pytest.raises`` to hold your driver to the bar."""
    with pytest.raises(AssertionError, match=r"cut_out: passed 0/2 .*lane changes, more than 2"):
        check_policy(MODEL, ["cut_out"], samples=2, not_worse_than="reference")
