"""torchrl's DQNLoss forward on plain tensors: the same numbers with a fraction of the Python work.

DQNLoss computes an update's loss through TensorDict copies, two parameter swaps (the online and
the target weights, each put into the one value network for its call), QValueModule and the TD(0)
estimator: about 2 of the ~8 ms an update took on these machines. ``DqnTensorLoss`` does the same
tensor operations in the same order, on the online Q-network as it is and on a copy of it bound
once to DQNLoss's target parameters (HardUpdate, SoftUpdate and ``load_state_dict`` change those
in place), so that the loss, the TD errors and the gradients are DQNLoss's bit for bit
(tests/agents/test_updates.py checks every variant the configuration allows). DQNLoss still owns
the parameters, the target network, its updater and the state dict; this replaces its forward only.
"""

from __future__ import annotations

import copy

import torch
import torch.nn.functional as F
from tensordict import TensorDictBase
from torchrl.modules import QValueActor
from torchrl.objectives import DQNLoss

DISTANCES = {"l2": F.mse_loss, "l1": F.l1_loss, "smooth_l1": F.smooth_l1_loss}  # torchrl's distance_loss
STEPS_KEY = "steps_to_next_obs"  # written by torchrl's MultiStep (n-step returns)


def q_network(actor: QValueActor) -> torch.nn.Module:
    """The Q-network inside a QValueActor ([TensorDictModule(qnet), QValueModule])."""
    return actor.module[0].module


class DqnTensorLoss:
    def __init__(self, loss: DQNLoss, actor: QValueActor, action_mask_key: str | None):
        self.online = q_network(actor)
        target_actor = copy.deepcopy(actor)
        loss.target_value_network_params.to_module(target_actor)  # bound for good, not for one call
        self.target = q_network(target_actor)
        self.double_dqn = loss.double_dqn
        self.distance = DISTANCES[loss.loss_function]
        self.mask_key = action_mask_key
        self.gamma = loss.value_estimator.gamma.to(next(self.online.parameters()).device)

    def inputs(self, sample: TensorDictBase) -> tuple:
        """What :meth:`terms` reads of a sampled batch, in its order."""
        nxt = sample["next"]
        masks = (sample[self.mask_key], nxt[self.mask_key]) if self.mask_key else (None, None)
        return (sample["observation"], sample["action"], nxt["observation"], nxt["reward"],
                nxt.get("terminated", nxt["done"]), *masks, sample.get(STEPS_KEY, None),
                sample.get("priority_weight", None))

    def _masked(self, q: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
        return q if mask is None else torch.where(mask, q, torch.finfo(q.dtype).min)  # QValueModule

    def terms(self, observation, action, next_observation, reward, terminated, mask, next_mask, steps,
              weights) -> tuple[torch.Tensor, torch.Tensor]:
        """The loss and the squared TD error ([batch, 1], DQNLoss's "td_error", the replay priority)."""
        predicted = torch.gather(self._masked(self.online(observation), mask), -1, index=action.unsqueeze(-1)).squeeze(-1)
        with torch.no_grad():  # DQNLoss reads these with detached or target weights: no graph either way
            next_q = self._masked(self.target(next_observation), next_mask)
            chooser = self._masked(self.online(next_observation), next_mask) if self.double_dqn else next_q
            next_value = next_q.gather(-1, torch.argmax(chooser, dim=-1).unsqueeze(-1))
        gamma = self.gamma if steps is None else self.gamma ** steps.view_as(reward)
        target = (reward + gamma * (~terminated).int() * next_value).squeeze(-1)  # td0_return_estimate
        with torch.no_grad():
            td_error = (predicted - target).pow(2).unsqueeze(-1)
        distance = self.distance(predicted, target, reduction="none")
        loss = distance.mean() if weights is None else (distance * weights).sum() / weights.sum()
        return loss, td_error
