"""Typed, validated configuration, one module per part: ``loader`` (what every section shares),
``env`` (the scenario), ``agent`` (networks, DQN, training) and ``experiment`` (the study).

Unknown keys, non-finite numbers and out-of-range values raise one :class:`ConfigError` that names
the key. The names below are importable from ``highway_sumo.config`` as before the split."""

from highway_sumo.config.loader import (
    Int, Bool, PositiveInt, RunSeed, Section, format_validation_error, PACKAGED_CONFIGS, config_path,
    parse_yaml, load_yaml,
)
from highway_sumo.config.env import (
    RoadConfig, SimulationConfig, VehicleConfig, IdmConfig, MobilConfig, SpeedChange, LaneChangeEvent,
    ActorConfig, TrafficConfig, EgoConfig, CompetentDriverConfig, SafetyMetricsConfig, ObservationFeature,
    ObservationConfig, ActionConfig, RewardConfig, SumoConfig, EnvConfig, AGENT_VIEW_KEYS, RUNTIME_KEYS,
    TRAINING_ONLY_KEYS, config_value, road_and_traffic_of, with_agent_view, make_config, load_config,
)
from highway_sumo.config.agent import (
    NetworkConfig, DqnConfig, ValidationConfig, ScenarioMixConfig, TrainingConfig, EvaluationConfig, EnvSource,
    AgentConfig, load_agent_config,
)
from highway_sumo.config.experiment import (
    QuickConfig, ExperimentConfig, updated_experiment, experiment_with_seeds, load_experiment_config,
)
