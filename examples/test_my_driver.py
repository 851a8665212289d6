"""Hold a driver to a bar in your own pytest suite: the critical scenarios of highway-sumo.

    pytest examples/test_my_driver.py

``check_policy`` drives the policy (a run folder, or reference / competent / idle / random) through
samples of the named scenarios and raises an AssertionError listing every failed sample and why,
where the policy passes a scenario less often than the bar. Samples are exact replays: the same
index gives the same scenario, so a failure reproduces with ``highway-sumo scenarios``.
"""

from pathlib import Path

from highway_sumo.evaluation.scenarios import check_policy

MODEL = Path(__file__).resolve().parents[1] / "models" / "best"  # your run folder here


def test_the_reference_passes_every_sample_of_a_braking_leader():
    check_policy("reference", ["decelerating_leader"], samples=2, min_pass_rate=1.0)


def test_my_driver_cuts_in_no_worse_than_the_reference():
    check_policy(MODEL, ["cut_in"], samples=2, not_worse_than="reference")
