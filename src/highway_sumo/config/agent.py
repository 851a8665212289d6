"""The agent config: the Q-network, DQN, training, model selection and evaluation of a run, and
agent YAMLs that inherit (``base:``) and name their env config."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from highway_sumo.config.env import EnvConfig, load_config
from highway_sumo.config.loader import (
    Bool, Int, PositiveInt, Section, _merge, config_path, format_validation_error, load_yaml,
)
from highway_sumo.errors import ConfigError
from highway_sumo.seeds import MAX_RUN_SEED


class NetworkConfig(Section):
    """Q-network: a shared trunk, then one head (mlp) or value + advantage streams (dueling)."""

    kind: Literal["mlp", "dueling"] = "dueling"
    trunk: tuple[PositiveInt, ...] = Field((256, 128), description="hidden units of the shared layers")
    stream_units: Int = Field(128, ge=1, description="units of the value and advantage streams (and the mlp head)")
    aggregation: Literal["max", "mean"] = Field(
        "max", description="dueling: Q = V + A - max A (paper eq. 19) or - mean A (Wang et al.)"
    )

    @model_validator(mode="after")
    def _some_layers(self) -> "NetworkConfig":
        if not self.trunk:
            raise ValueError("trunk: give at least one hidden layer, e.g. [256, 128]")
        return self


class DqnConfig(Section):
    gamma: float = Field(0.8, gt=0, le=1)
    learning_rate: float = Field(
        5e-4, gt=0, description="Adam step size; the paper's 0.2 is a tabular Q-learning rate, not an optimiser's"
    )
    batch_size: Int = Field(64, ge=1)
    buffer_size: Int = Field(15000, ge=1)
    warmup_frames: Int = Field(256, ge=0, description="frames collected before the first update")
    updates_per_frame: float = Field(1.0, gt=0)
    loss: Literal["l2", "smooth_l1"] = "l2"
    double_dqn: Bool = False
    target_update: Literal["hard", "soft"] = "hard"
    hard_update_period: Int = Field(50, ge=1, description="updates between target-network copies")
    soft_update_tau: float = Field(0.005, gt=0, le=1)
    grad_clip_norm: float | None = Field(10.0, gt=0)
    epsilon_start: float = Field(1.0, ge=0, le=1)
    epsilon_end: float = Field(0.05, ge=0, le=1)
    epsilon_schedule: Literal["exponential", "linear"] = Field(
        "exponential", description="exponential: eps_end + (eps_start - eps_end) exp(-t / epsilon_anneal_frames), "
        "rl-agents' EpsilonGreedy, whose tau = 6000 the paper's values match; linear: eps_end reached at frame "
        "epsilon_anneal_frames (torchrl's EGreedyModule)"
    )
    epsilon_anneal_frames: Int = Field(6000, ge=1, description="exponential: time constant tau; linear: length")
    mask_actions: Bool = Field(
        False, description="exploration and the greedy choice consider only the meaningful actions of "
        "info['action_mask'] (a meaningless one acts as IDLE anyway)"
    )
    prioritized_replay: Bool = False
    priority_alpha: float = Field(0.6, ge=0)
    priority_beta: float = Field(0.4, ge=0)
    n_step: Int = Field(1, ge=1, description="n-step returns (torchrl MultiStep); 1 = plain TD(0)")
    compile: Bool = Field(
        False, description="torch.compile the DQN loss: 1.2-1.7x the updates per second after a compile of ~20-40 s "
        "(needs a C compiler); the results differ from eager mode in the last floating-point digits"
    )
    fused_adam: Bool = Field(
        False, description="Adam's fused kernel (several times faster a step than the default foreach one, "
        "whose results equal the single-tensor loop's bit for bit); its results differ in the last digits"
    )

    @model_validator(mode="after")
    def _epsilon_falls(self) -> "DqnConfig":
        if self.epsilon_end > self.epsilon_start:
            raise ValueError(f"epsilon_end ({self.epsilon_end}) must not exceed epsilon_start ({self.epsilon_start})")
        if self.buffer_size < self.batch_size:  # every update would sample a batch from fewer transitions
            raise ValueError(f"buffer_size ({self.buffer_size}) must be at least batch_size ({self.batch_size})")
        return self


class ValidationConfig(Section):
    """Model selection on validation seeds (disjoint from training and test seeds, see seeds.py), as
    Stable-Baselines3's EvalCallback keeps a best model: every ``every_episodes`` the greedy network is
    kept as a candidate; after training each candidate drives ``episodes`` validation episodes and
    ``model.pt`` becomes, of the candidates that collide in at most ``collision_rate_limit`` of them,
    the one with the highest mean normalised return (eq. 27); where none is that safe, the one with
    the fewest collisions (then the highest return); with ``ensemble`` > 1, the mean of the best few.
    With ``scenario_samples``, the candidates also drive critical-scenario samples, and those within
    the collision limit rank by fewest failed samples first.
    The last network stays in ``model_last.pt``."""

    episodes: Int = Field(0, ge=0, description="validation episodes per candidate; 0 = off (model.pt is the last "
                          "network)")
    every_episodes: Int = Field(100, ge=1, description="training episodes between candidates (the last network is "
                                "one too)")
    collision_rate_limit: float = Field(
        0.0, ge=0, le=1, description="candidates colliding in at most this share of the validation episodes compete "
        "on return; 0: only collision-free ones (with none, the fewest collisions win)")
    ensemble: Int = Field(1, ge=1, description="model.pt averages the Q-values of this many of the best candidates "
                          "(ranked as above: within the limit by return, then by fewest collisions); 1: the best one")
    check_episodes: Int = Field(0, ge=0, description="the chosen model then drives this many further validation "
                                "episodes, not those it was chosen on: an estimate free of the selection's optimism "
                                "(train_summary.json, model_validation.json); 0 = none")
    scenarios: tuple[str, ...] = Field((), description="critical scenarios (configs/scenarios/) each candidate also "
                                       "drives, scenario_samples samples of each (validation sample indices, seeds.py)")
    scenario_samples: Int = Field(0, ge=0, description="samples per scenario; candidates within the collision limit "
                                  "then rank by fewest failed samples before return; 0 = random traffic only")
    workers: Int = Field(1, ge=1, le=64, description="processes that score candidates side by side (each its own "
                         "SUMO); the scores are the same for any number")
    while_training: Bool = Field(
        False, description="score each candidate in one more process while training goes on (the newest first), "
        "so that little is left to score when training ends: worth it where training leaves a core idle; "
        "model.pt is the same either way")
    stop_hopeless: Bool = Field(
        True, description="stop scoring a candidate once it cannot be one of model.pt's networks: it collided more "
        "often than the limit allows and than each of `ensemble` fully scored candidates (which then all rank above "
        "it). model.pt is the same as with every candidate scored in full; the stopped candidate's row of "
        "validation.csv holds the episodes it drove (stopped: true)")

    @model_validator(mode="after")
    def _scenarios_named(self) -> "ValidationConfig":
        if self.scenario_samples > 0 and not self.scenarios:
            raise ValueError("scenario_samples > 0 needs at least one scenario in scenarios")
        return self


class ScenarioMixConfig(Section):
    """Training on random traffic mixed with sampled critical scenarios (configs/scenarios/): each
    training episode is, with probability ``share`` (drawn from its seed), a sample of one of
    ``scenarios`` (chosen from the seed too), of a sample index outside those ``highway-sumo scenarios``
    tests (seeds.py: 3e9 + the episode's seed)."""

    share: float = Field(0.0, ge=0, le=1, description="the share of training episodes that are critical "
                         "scenarios; 0 = random traffic only")
    scenarios: tuple[str, ...] = Field((), description="shipped scenario names (or YAML paths) to draw from")

    @model_validator(mode="after")
    def _named(self) -> "ScenarioMixConfig":
        if self.share > 0 and not self.scenarios:
            raise ValueError("share > 0 needs at least one scenario in scenarios")
        return self


class TrainingConfig(Section):
    episodes: Int = Field(2000, ge=1)
    seed: Int = Field(0, ge=0, lt=MAX_RUN_SEED)
    workers: Int = Field(1, ge=1, description="environment worker processes, one SUMO each")
    controlled_vehicles: Int = Field(
        1, ge=1, description="cars of the ring road (road.network ring) that the one policy drives and learns "
        "from at once, the ego among them (parameter sharing: a batch of agents in one SUMO, "
        "highway_sumo.parallel_env); each agent's episode is a row of metrics.csv, and training.episodes counts "
        "those rows (a run ends with a whole simulation episode); more than 1 needs workers 1 and no scenario_mix"
    )
    frames_per_batch: Int = Field(10, ge=1, description="frames collected between bursts of updates")
    collection: Literal["sync", "async"] = Field(
        "sync", description="sync: collect, then learn, one after the other (reproducible bit for bit); async: the "
        "environments run in a collector process while this one learns, the policy's weights sent after each "
        "batch's updates (faster on two or more cores, not reproducible: which weights act depends on timing)"
    )
    collector_start_timeout_s: float = Field(
        300.0, gt=0, description="async collection: how long the collector process may take to start before "
        "it is killed and started once more (torchrl 0.14.1's start can hang, rarely)"
    )
    checkpoint_every_episodes: Int = Field(100, ge=1)
    checkpoint_every_s: float = Field(
        60.0, gt=0, description="also checkpoint when this long has passed since the last one: a kill loses "
        "at most this much training"
    )
    torch_threads: Int = Field(1, ge=1)
    device: str = Field(
        "cpu", pattern=r"^(cpu|auto|cuda(:\d+)?)$", description="where the networks, the replay buffer and the "
        "gradient steps live: cpu, cuda, cuda:N, or auto (cuda when torch finds one, else cpu); the environments "
        "always run on the CPU"
    )
    validation: ValidationConfig = ValidationConfig()
    scenario_mix: ScenarioMixConfig = ScenarioMixConfig()
    loggers: tuple[Literal["csv", "tensorboard", "wandb"], ...] = Field(
        ("csv",), description="torchrl loggers of each episode's scalars, in RUN/logs, beside metrics.csv"
    )


class EvaluationConfig(Section):
    episodes: Int = Field(50, ge=1)


class EnvSource(Section):
    config: str | None = Field(None, description="env YAML, relative to this file; null = the paper scenario")
    overrides: dict[str, Any] = Field(default_factory=dict)


class AgentConfig(Section):
    name: str = "ddqn"
    env: EnvSource = EnvSource()
    network: NetworkConfig = NetworkConfig()
    dqn: DqnConfig = DqnConfig()
    training: TrainingConfig = TrainingConfig()
    evaluation: EvaluationConfig = EvaluationConfig()


def _config_ref(ref: str, folder: Path, kind: str) -> Path:
    """A config that a YAML in ``folder`` names: a path relative to it, or a shipped name (``base: ddqn``)."""
    relative = folder / ref
    return relative if relative.exists() or relative.suffix in (".yaml", ".yml") else config_path(ref, kind)


def _agent_yaml(path: Path, top_dir: Path, seen: tuple[Path, ...] = ()) -> dict[str, Any]:
    """An agent YAML with its ``base:`` chain merged under it (``base`` relative to the file naming it).
    An ``env.config`` set in a base file is rewritten relative to ``top_dir``, the folder of the YAML loaded."""
    data = load_yaml(path)
    env = data.get("env")
    if isinstance(env, dict) and isinstance(env.get("config"), str):
        data["env"] = dict(env, config=os.path.relpath(_config_ref(env["config"], path.parent, "env"), top_dir))
    base = data.pop("base", None)
    if base is None:
        return data
    base_path = _config_ref(str(base), path.parent, "agent").resolve()
    if base_path in seen:
        raise ConfigError(f"{path}: base {base} includes itself")
    return _merge(_agent_yaml(base_path, top_dir, (*seen, base_path)), data)


def load_agent_config(path: str | Path, **overrides: Any) -> tuple[AgentConfig, EnvConfig]:
    """An agent YAML (which may name a ``base:`` YAML it changes) and the env config it names
    (resolved relative to the YAML that names it). ``path`` may be a shipped name (``ddqn``)."""
    path = config_path(path, "agent")
    data = _merge(_agent_yaml(path.resolve(), path.resolve().parent), overrides)
    try:
        agent = AgentConfig.model_validate(data)
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, str(path), AgentConfig)) from None
    env_path = None if agent.env.config is None else (path.parent / agent.env.config)
    env = load_config(env_path, **agent.env.overrides)
    return agent, env
