"""The judge's negative controls: degenerate drivers fail the families where what they do obstructs or
endangers, and the baselines pass what they should. A judge that a degenerate driver passes is broken.

Ten development samples a family (the first ten), real SUMO; each driver is a test of its own so that
pytest-xdist spreads them.
"""

import pytest

from highway_sumo.env.scenarios import scenario_names
from highway_sumo.evaluation.scenarios import run_scenarios

SAMPLES = 10
EVERY_FAMILY = tuple(scenario_names())
# Where each degenerate driver obstructs or endangers the traffic:
MUST_FAIL = {
    # stopping dead obstructs everywhere: even behind a braking leader or a queue the competent driver
    # gets further before it stops
    "brake": EVERY_FAMILY,
    # 10 m/s is slower than the traffic (cut_in, fast_approach, mixed_speeds), and it cannot stop for a
    # car that stops ahead (cut_out, decelerating_leader, stopped_vehicle); in a stop-and-go queue end
    # crawling can be what the queue allows
    "crawl": ("cut_in", "cut_out", "decelerating_leader", "fast_approach", "mixed_speeds", "stopped_vehicle"),
    # never reacting runs into whatever brakes or stands ahead; a cut-in at the ego's speed, or random
    # traffic that happens to flow, can leave an idler unharmed
    "idle": ("cut_out", "decelerating_leader", "fast_approach", "queue_end", "stopped_vehicle"),
    # weaving at random: collisions, forced braking and more lane changes than a family allows
    "random": EVERY_FAMILY,
}


@pytest.mark.parametrize("policy", sorted(MUST_FAIL))
def test_a_degenerate_driver_fails_where_it_obstructs_or_endangers(policy):
    families, samples = run_scenarios([policy], MUST_FAIL[policy], samples=SAMPLES, out_dir=None)
    for row in families.itertuples():
        assert row.samples - row.passed >= 0.9 * row.samples, (
            f"{policy} passes {row.passed}/{row.samples} of {row.scenario}: "
            + "; ".join(samples.loc[(samples["scenario"] == row.scenario) & samples["passed"], "parameters"]))


def test_the_reference_and_the_competent_driver_pass_what_they_should():
    families, samples = run_scenarios(["reference", "competent"], samples=SAMPLES, out_dir=None)
    reference = families[families["policy"] == "reference"]
    assert (reference["passed"] == SAMPLES).all(), reference[["scenario", "passed"]]
    competent = samples[samples["policy"] == "competent"]
    # it is its own baseline: it never fails on progress or on the traffic behind, and it makes no lane change
    assert not competent["failed_progress"].any() and not competent["failed_comfort"].any()
    assert not competent["failed_criteria"].str.contains("rear").any()
    assert (competent["lane_changes"] == 0).all()
    # where it collides, the sample is one no driver that brakes in its lane avoids, and the tables say so
    assert (competent["collision"] == ~competent["avoidable"]).all()
    for row in families[families["policy"] == "competent"].itertuples():
        if row.scenario == "cut_out":  # a revealed stopped car within its stopping distance
            assert row.collisions == row.unavoidable_collisions >= 1
        else:
            assert row.passed >= 0.9 * SAMPLES, row


# On the driver study's safety layer (configs/policies/layer.yaml) the layer's braking keeps a degenerate driver
# from the collisions above, so the judge can fail it only where it obstructs. Measured on these samples (issue
# 44): brake fails 69 of 70, crawl cut_in, fast_approach and mixed_speeds (it is slower than the traffic) but
# passes where the layer stops it for what stands ahead; random on the layer passes 58 of 70 and IDLE 65: the
# layer's 10 s bound keeps random's lane changes within the families' bound. On the layer the samples measure
# the layer; random traffic's progress against the blind controls (timer_layer) is what judges its tactics.
ON_THE_LAYER_MUST_FAIL = {
    "brake": EVERY_FAMILY,
    "crawl": ("cut_in", "fast_approach", "mixed_speeds"),
}


@pytest.mark.parametrize("policy", sorted(ON_THE_LAYER_MUST_FAIL))
def test_on_the_layer_a_degenerate_driver_still_fails_where_it_obstructs(policy):
    from functools import partial

    import pandas as pd
    from tqdm import tqdm

    from highway_sumo.agents.reference import fixed_policy, layer_overrides
    from highway_sumo.env.scenarios import load_scenarios, sample
    from highway_sumo.evaluation.policy import PolicySpec, policy_act
    from highway_sumo.rollout import runner

    concretes = [sample(s, k) for s in load_scenarios(list(ON_THE_LAYER_MUST_FAIL[policy])) for k in range(SAMPLES)]
    act, overrides = fixed_policy(policy, 0)
    with tqdm(disable=True) as bar:
        baselines = runner.competent_baselines(concretes, 1, bar)
        rows = runner.samples(partial(policy_act, PolicySpec.parse(policy)), concretes, None,
                              {**overrides, **layer_overrides()}, baselines, None, 1, bar, act)
    table = pd.DataFrame(rows)
    assert not table["collision"].any()  # the layer keeps it safe ...
    for scenario, group in table.groupby("scenario"):  # ... and the judge still fails it for obstructing
        assert (~group["passed"]).sum() >= 0.9 * len(group), f"{policy} on the layer passes {scenario}"


def test_the_competent_drivers_cut_in_trigger_is_a_knob_that_acts():
    # esmini's ALKS reference driver reacts to a cut-in only under a TTC of 2 s; R157's model as written
    # (the default, null) to every perceived one: the sample's baseline moves with it
    from highway_sumo.env.scenarios import load_scenario, sample
    from highway_sumo.rollout.samples import competent_baseline

    concrete = sample(load_scenario("cut_in"), 0)
    every = competent_baseline(concrete)
    gated = competent_baseline(concrete, {"cut_in_reaction_ttc_s": 2.0})
    assert every == competent_baseline(concrete, {"cut_in_reaction_ttc_s": None})
    assert gated["distance"] != every["distance"]
