"""DQN and dueling DQN from torchrl parts: QValueActor, EGreedyModule, DQNLoss with a target
network, Hard/SoftUpdate, a TensorDict replay buffer (uniform or prioritized) and n-step returns.
DQNLoss's forward is computed by agents/dqn_loss.py, with the same numbers in less time."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Callable

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictSequential
from torchrl.data import LazyTensorStorage, TensorDictPrioritizedReplayBuffer, TensorDictReplayBuffer
from torchrl.data.postprocs import MultiStep
from torchrl.data.replay_buffers.samplers import RandomSampler
from torchrl.modules import EGreedyModule, QValueActor
from torchrl.objectives import DQNLoss, HardUpdate, SoftUpdate

from highway_sumo.agents.dqn_loss import STEPS_KEY, DqnTensorLoss, q_network
from highway_sumo.agents.qnets import build_qnet
from highway_sumo.config import AgentConfig
from highway_sumo.errors import ConfigError

PRIORITY_KEY = "td_error"  # the squared TD error, where DQNLoss writes it and the prioritized buffer reads it


@dataclass
class DqnAgent:
    config: AgentConfig
    actor: QValueActor  # greedy
    epsilon_greedy: EGreedyModule  # epsilon and its schedule
    explore: TensorDictSequential  # actor then epsilon-greedy
    loss: DQNLoss
    target_updater: HardUpdate | SoftUpdate
    optimizer: torch.optim.Optimizer
    replay: TensorDictReplayBuffer
    multistep: MultiStep | None
    tensor_loss: DqnTensorLoss  # DQNLoss's forward on plain tensors
    compute_loss: Callable[..., tuple[torch.Tensor, torch.Tensor]]  # its ``terms``, or their torch.compile'd form
    replayed_keys: list  # what the loss reads: the replay buffer holds only these

    def update(self) -> tuple[float, float]:
        """One gradient step on a sampled batch; returns (loss, mean |TD error|)."""
        sample = self.replay.sample()
        loss, td_error = self._loss(sample)
        sample.set(PRIORITY_KEY, td_error)
        self.optimizer.zero_grad()
        loss.backward()
        clip = self.config.dqn.grad_clip_norm
        if clip is not None:
            torch.nn.utils.clip_grad_norm_(self.loss.parameters(), clip)
        self.optimizer.step()
        self.target_updater.step()
        if self.config.dqn.prioritized_replay:
            self.replay.update_tensordict_priority(sample)
        # the squared TD error, as torchrl's DQNLoss gives it (its replay priority)
        return float(loss.detach()), float(td_error.sqrt().mean())

    def _loss(self, sample: TensorDictBase) -> tuple[torch.Tensor, torch.Tensor]:
        """With ``dqn.compile`` a call may compile: a failure there names the key to turn off."""
        try:
            return self.compute_loss(*self.tensor_loss.inputs(sample))
        except Exception as err:  # inductor raises many kinds (no compiler, unsupported op, ...)
            if not self.config.dqn.compile:
                raise
            raise ConfigError(f"dqn.compile: torch.compile of the DQN loss failed ({type(err).__name__}: "
                              f"{str(err).splitlines()[0] if str(err) else ''}); set dqn.compile: false") from err

    def store(self, batch: TensorDictBase) -> None:
        """Add a collected batch ([workers, time]) to the replay buffer, as n-step transitions if configured."""
        if self.multistep is not None:
            batch = self.multistep(batch.clone())
        self.replay.extend(batch.select(*self.replayed_keys).reshape(-1))

    def state_dict(self) -> dict:
        return {
            "loss": self.loss.state_dict(),  # online and target networks
            "optimizer": self.optimizer.state_dict(),
            "greedy": self.epsilon_greedy.state_dict(),  # epsilon (the key of every checkpoint written so far)
            "replay": self.replay.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.loss.load_state_dict(state["loss"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.epsilon_greedy.load_state_dict(state["greedy"])
        self.replay.load_state_dict(to_device(state["replay"], self.loss_device))

    @property
    def loss_device(self) -> torch.device:
        return next(self.loss.parameters()).device


def to_device(state, device: torch.device):
    """``state`` (nested dicts, tensors, tensordicts) on ``device``; a state dict keeps its attributes.
    Checkpoints are read onto the CPU, and an empty lazy storage keeps the device of what it loads."""
    if isinstance(state, (torch.Tensor, TensorDictBase)):
        return state.to(device)
    if isinstance(state, dict):
        moved = copy.copy(state)  # keeps a state dict's attributes (tensordict reads its batch size there)
        for key, value in state.items():
            moved[key] = to_device(value, device)
        return moved
    return state


class ExponentialEGreedy(EGreedyModule):
    """Epsilon-greedy with rl-agents' schedule: eps = eps_end + (eps_init - eps_end) exp(-t / tau),
    t the frames collected so far (torchrl's EGreedyModule anneals linearly)."""

    def __init__(self, spec, eps_init: float, eps_end: float, tau: int, **kwargs):
        super().__init__(spec, eps_init=eps_init, eps_end=eps_end, annealing_num_steps=tau, **kwargs)
        self.register_buffer("frames_seen", torch.zeros((), dtype=torch.float64))

    def step(self, frames: int = 1) -> None:
        self.frames_seen += frames
        decay = torch.exp(-self.frames_seen / self.annealing_num_steps).to(self.eps.dtype)
        self.eps.data.copy_(self.eps_end + (self.eps_init - self.eps_end) * decay)


ACTION_MASK_KEY = "action_mask"


def build_actor(config: AgentConfig, observation_shape: tuple[int, ...], action_spec,
                members: int = 1) -> QValueActor:
    """The greedy Q-value actor: argmax over the Q-network's outputs (over the meaningful actions
    only, read from ``action_mask``, with ``dqn.mask_actions``); with ``members`` > 1, over the mean
    of that many networks' outputs (a selected ensemble, see training/selection.py)."""
    qnet = build_qnet(config.network, observation_shape, int(action_spec.n), members)
    mask_key = ACTION_MASK_KEY if config.dqn.mask_actions else None
    return QValueActor(qnet, in_keys=["observation"], spec=action_spec, action_space="categorical",
                       action_mask_key=mask_key)


def ensemble_actor_state(config: AgentConfig, observation_shape: tuple[int, ...], action_spec,
                         member_states: list[dict]) -> dict:
    """The state of ``build_actor(..., members=len(member_states))`` whose networks are those of the
    single actors ``member_states`` (state dicts of ``build_actor(...)``)."""
    ensemble = build_actor(config, observation_shape, action_spec, members=len(member_states))
    for target, state in zip(q_network(ensemble).members, member_states):
        single = build_actor(config, observation_shape, action_spec)
        single.load_state_dict(state)
        target.load_state_dict(q_network(single).state_dict())
    return ensemble.state_dict()


def build_exploration(config: AgentConfig, action_spec) -> EGreedyModule:
    dqn = config.dqn
    mask_key = ACTION_MASK_KEY if dqn.mask_actions else None
    if dqn.epsilon_schedule == "exponential":
        return ExponentialEGreedy(action_spec, dqn.epsilon_start, dqn.epsilon_end, dqn.epsilon_anneal_frames,
                                  action_mask_key=mask_key)
    return EGreedyModule(action_spec, eps_init=dqn.epsilon_start, eps_end=dqn.epsilon_end,
                         annealing_num_steps=dqn.epsilon_anneal_frames, action_mask_key=mask_key)


def build_dqn(config: AgentConfig, observation_shape: tuple[int, ...], action_spec,
              device: torch.device | str = "cpu") -> DqnAgent:
    """``action_spec``: the per-env (unbatched) categorical action spec; ``device`` holds the networks,
    the replay buffer and the gradient steps."""
    dqn = config.dqn
    actor = build_actor(config, observation_shape, action_spec).to(device)
    epsilon_greedy = build_exploration(config, action_spec).to(device)
    loss = DQNLoss(actor, loss_function=dqn.loss, delay_value=True, double_dqn=dqn.double_dqn,
                   action_space=action_spec)
    loss.make_value_estimator(gamma=dqn.gamma)
    if dqn.target_update == "hard":
        updater = HardUpdate(loss, value_network_update_interval=dqn.hard_update_period)
    else:
        updater = SoftUpdate(loss, tau=dqn.soft_update_tau)
    storage = LazyTensorStorage(dqn.buffer_size, device=device)
    if dqn.prioritized_replay:
        replay = TensorDictPrioritizedReplayBuffer(alpha=dqn.priority_alpha, beta=dqn.priority_beta, storage=storage,
                                                   batch_size=dqn.batch_size, priority_key=PRIORITY_KEY)
    else:
        replay = TensorDictReplayBuffer(storage=storage, sampler=RandomSampler(), batch_size=dqn.batch_size)
    multistep = MultiStep(gamma=dqn.gamma, n_steps=dqn.n_step) if dqn.n_step > 1 else None
    # foreach: the same numbers as torch's CPU default (a loop over tensors), bit for bit, in fewer kernels.
    optimizer = torch.optim.Adam(loss.parameters(), lr=dqn.learning_rate, foreach=not dqn.fused_adam,
                                 fused=dqn.fused_adam or None)
    tensor_loss = DqnTensorLoss(loss, actor, ACTION_MASK_KEY if dqn.mask_actions else None)
    compute_loss = torch.compile(tensor_loss.terms, dynamic=False) if dqn.compile else tensor_loss.terms
    # the replay buffer keeps what the loss reads (a sample of fewer keys is cheaper; the same indices are drawn)
    replayed_keys = [*sorted(loss.in_keys, key=str), *([STEPS_KEY] if multistep is not None else [])]
    return DqnAgent(config, actor, epsilon_greedy, TensorDictSequential(actor, epsilon_greedy), loss, updater,
                    optimizer, replay, multistep, tensor_loss, compute_loss, replayed_keys)
