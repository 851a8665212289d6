"""The experiment config: the study end to end (methods, training seeds, test episodes, the
adaptability scenario, --quick)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import Field, ValidationError, model_validator

from highway_sumo.config.agent import AgentConfig, load_agent_config
from highway_sumo.config.env import EnvConfig, make_config
from highway_sumo.config.loader import Int, RunSeed, Section, config_path, format_validation_error, load_yaml
from highway_sumo.errors import ConfigError


class QuickConfig(Section):
    """``--quick``: the same pipeline, scaled down to minutes."""

    episodes: Int = Field(20, ge=1)
    seeds: tuple[RunSeed, ...] = Field((0,), min_length=1)
    test_episodes: Int = Field(3, ge=2)
    episode_s: float = Field(15.0, gt=0)


class ExperimentConfig(Section):
    name: str = "paper"
    methods: dict[str, str] = Field(
        default_factory=lambda: {"dqn": "../agent/dqn.yaml", "ddqn": "../agent/ddqn.yaml"},
        description="method name -> agent YAML (relative to this file)",
    )
    seeds: tuple[RunSeed, ...] = Field((0, 1, 2), min_length=1, description="training seeds per method")
    test_episodes: Int = Field(50, ge=2, description="held-out test seeds, the same for every method")
    adaptability: dict[str, Any] = Field(
        default_factory=lambda: {"traffic": {"vehicles": 40, "density": 1.5, "initial_speed_mps": [17.0, 21.0]}},
        description="env overrides of the similar but unseen scenario (section IV.C)",
    )
    parallel_jobs: Int = Field(2, ge=1, description="independent runs at once (processes, or Ray tasks)")
    reference_curve_episodes: Int = Field(
        200, ge=1, description="training seeds the reference model drives per run seed, for the reference level in "
        "Fig. 5-7 (it does not learn: a few hundred episodes give its level)"
    )
    quick: QuickConfig = QuickConfig()

    @model_validator(mode="after")
    def _methods(self) -> "ExperimentConfig":
        if not self.methods:
            raise ValueError("methods must name at least one agent config")
        if "reference" in self.methods:
            raise ValueError("'reference' is built in; do not list it under methods")
        for seeds, key in ((self.seeds, "seeds"), (self.quick.seeds, "quick.seeds")):
            if len(set(seeds)) != len(seeds):
                raise ValueError(f"{key}: a training seed is given twice ({list(seeds)})")
        return self


def updated_experiment(experiment: ExperimentConfig, source: str, **updates: Any) -> ExperimentConfig:
    """``experiment`` with top-level keys replaced, validated again (model_copy would not check them)."""
    try:
        return ExperimentConfig.model_validate({**experiment.model_dump(), **updates})
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, source)) from None


def experiment_with_seeds(experiment: ExperimentConfig, seeds: list[int]) -> ExperimentConfig:
    """``--seeds``: these training seeds, with and without ``--quick`` (quick.seeds is replaced too)."""
    quick = {**experiment.quick.model_dump(), "seeds": seeds}
    return updated_experiment(experiment, "--seeds", seeds=seeds, quick=quick)


def load_experiment_config(path: str | Path) -> tuple[ExperimentConfig, dict[str, tuple[AgentConfig, EnvConfig]]]:
    """The experiment YAML (or a shipped name: ``paper``) and, per method, its agent and env configs."""
    path = config_path(path, "experiments")
    try:
        experiment = ExperimentConfig.model_validate(load_yaml(path))
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, str(path))) from None
    methods = {name: load_agent_config(path.parent / agent) for name, agent in experiment.methods.items()}
    for _, env in methods.values():  # the adaptability scenario must be one, before any training starts
        make_config(env.model_dump(mode="json"), source=f"{path}: adaptability", **experiment.adaptability)
    return experiment, methods
