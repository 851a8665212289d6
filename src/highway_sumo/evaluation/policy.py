"""What drives the ego in an evaluation, named once: a trained run folder, a named fixed policy, or a
Stable-Baselines3 model.

``PolicySpec.parse`` turns the command line's ``--policy`` into one of the three: the bare names
``reference``, ``idle`` and ``random`` are the fixed policies of agents/reference.py; a ``.zip`` file is an
SB3 model (agents/sb3_policy.py: it drives wherever it is put, as a fixed policy does, or, saved beside its
env config, with that config's observation and controller, as a run does); anything else
is a run folder (a folder literally called ``reference`` is reached as ``./reference``).
``load_policy`` then gives the function that acts, the scenario it drives in by default, and
where its results go.
"""

from __future__ import annotations

import difflib
import logging
from dataclasses import dataclass
from pathlib import Path

from highway_sumo.agents.reference import FIXED_POLICIES, fixed_policy
from highway_sumo.agents.sb3_policy import check_sb3_model, sb3_env_file, sb3_policy
from highway_sumo.config import EnvConfig, EvaluationConfig, load_config
from highway_sumo.env.actions import Policy
from highway_sumo.errors import ArgumentError
from highway_sumo.training.run_files import RunFolder, RunFolderError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class PolicySpec:
    fixed: str | None = None  # one of FIXED_POLICIES
    run: Path | None = None  # a run folder holding config.yaml and model.pt
    model: str = "model.pt"  # the run's network file (model_last.pt: the last one where model.pt was selected)
    task: str | None = None  # a benchmark task: tuned_reference and frontier drive with that task's own parameters
    sb3: Path | None = None  # a Stable-Baselines3 model's .zip

    def __post_init__(self):
        if sum(kind is not None for kind in (self.fixed, self.run, self.sb3)) != 1:
            raise ValueError("a PolicySpec is one of a fixed policy, a run folder and an SB3 model")
        if self.fixed is not None and self.fixed not in FIXED_POLICIES:
            raise ValueError(f"unknown fixed policy {self.fixed!r}: one of {', '.join(FIXED_POLICIES)}")

    @classmethod
    def parse(cls, policy: "str | Path | PolicySpec", model: str | None = None) -> "PolicySpec":
        if isinstance(policy, PolicySpec):
            return policy
        if isinstance(policy, str) and policy in FIXED_POLICIES:
            if model is not None:
                raise ArgumentError("model", model, f"names a network file of a run folder, not of the {policy} policy")
            return cls(fixed=policy)
        if isinstance(policy, str) and "/" not in policy and not Path(policy).exists():  # a bare name: a typo?
            raise ArgumentError("policy", policy, unknown_policy(policy))
        if Path(policy).suffix == ".zip":
            if model is not None:
                raise ArgumentError("model", model, "names a network file of a run folder, not of an SB3 model")
            return cls(sb3=Path(policy))
        return cls(run=Path(policy), model=model or "model.pt")


def unknown_policy(name: str) -> str:
    """Why ``name`` names no policy: no such folder, the fixed policy it comes closest to, and every one."""
    close = difflib.get_close_matches(name, FIXED_POLICIES, n=1, cutoff=0.6)
    hint = f"did you mean {close[0]}? " if close else ""
    return (f"neither a fixed policy nor a run folder (no such folder); {hint}the fixed policies: "
            f"{', '.join(FIXED_POLICIES)}")


@dataclass(frozen=True)
class LoadedPolicy:
    act: Policy | None  # None: not loaded here (load_policy's act=False)
    name: str  # the fixed policy's name, or the run's agent name
    env_config: EnvConfig | None  # the run's scenario; None: a fixed policy drives wherever it is put
    env_overrides: dict  # what the policy needs of the env (the reference drives through ego.driver)
    default_out: Path
    default_episodes: int


def load_policy(spec: PolicySpec, seed: int = 0, act: bool = True) -> LoadedPolicy:
    """The policy ``spec`` names; ``seed`` seeds the random policy. ``act=False``: a run's network is not
    loaded here (its ``act`` is None), for a caller whose worker processes load it themselves: this process
    then never imports torch (~5 s)."""
    if spec.fixed is not None:
        act, overrides = fixed_policy(spec.fixed, seed, spec.task)
        return LoadedPolicy(act, spec.fixed, None, overrides, Path("runs") / spec.fixed / "evaluation",
                            EvaluationConfig().episodes)  # a run's own: its evaluation.episodes
    if spec.sb3 is not None:
        check_sb3_model(spec.sb3)  # said now, not by every worker
        trained_in = sb3_env_file(spec.sb3)  # where it was saved with its env, it drives as a run does
        return LoadedPolicy(sb3_policy(spec.sb3) if act else None, spec.sb3.stem,
                            load_config(trained_in) if trained_in.exists() else None, {},
                            spec.sb3.with_name(f"{spec.sb3.stem}_evaluation"), EvaluationConfig().episodes)
    run = RunFolder(spec.run)
    agent_config, env_config = run.read_config()
    if run.state != "finished":  # a kill, an interrupted selection: say which network drives
        log.warning("%s has not finished (no %s): %s is the network it last wrote, not a selected one; "
                    "--resume the run (or highway-sumo select it) first", spec.run, run.summary.name, spec.model)
    network = run.root / spec.model
    if not network.exists():  # said now, not by every worker
        raise RunFolderError(f"{network} does not exist")
    greedy = None
    if act:
        # Imported here: torch and torchrl take ~5 s to import, which a fixed policy, a caller whose workers
        # act, and every bad-input error of evaluate and scenarios do not have to wait for.
        from highway_sumo.training.greedy import greedy_policy

        greedy = greedy_policy(run, network)
    return LoadedPolicy(greedy, agent_config.name, env_config, {},
                        run.root / "evaluation", agent_config.evaluation.episodes)


def policy_act(spec: PolicySpec) -> Policy:
    """The function that acts for ``spec``: what a rollout worker makes for itself (``functools.partial(policy_act,
    spec)`` travels between processes, a policy function does not)."""
    return load_policy(spec).act
