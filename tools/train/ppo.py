"""PPO (clipped surrogate, generalised advantage estimation, clipped value loss, KL-adaptive
learning rate as rsl_rl does it) over one rollout of every world.

Episode ends inside a rollout are boundaries for the advantages. A fall is terminal (no future
reward); a timeout or leaving the pipe is a truncation: the reward of that step gets gamma x the
critic's value of the state the episode ended in, so cutting an episode short is not a penalty.
"""

import torch


class Rollout:
    def __init__(self, steps, num_worlds, obs_size):
        self.obs = torch.zeros(steps, num_worlds, obs_size)
        self.actions = torch.zeros(steps, num_worlds, 12)
        self.log_probs = torch.zeros(steps, num_worlds)
        self.means = torch.zeros(steps, num_worlds, 12)
        self.values = torch.zeros(steps, num_worlds)
        self.rewards = torch.zeros(steps, num_worlds)
        self.ended = torch.zeros(steps, num_worlds)
        self.std = None
        self.advantages = None
        self.returns = None

    def finish(self, last_value, gamma, lam):
        """Advantages and returns, from the value of the observation after the last step."""
        steps = self.rewards.shape[0]
        advantages = torch.zeros_like(self.rewards)
        running = torch.zeros_like(last_value)
        next_value = last_value
        for t in reversed(range(steps)):
            cont = 1.0 - self.ended[t]
            delta = self.rewards[t] + gamma * next_value * cont - self.values[t]
            running = delta + gamma * lam * cont * running
            advantages[t] = running
            next_value = self.values[t]
        self.advantages = advantages
        self.returns = advantages + self.values


def gaussian_kl(mean_old, std_old, mean_new, std_new):
    """KL(old || new) of diagonal Gaussians, summed over the action dimensions."""
    return torch.sum(torch.log(std_new / std_old) + (std_old ** 2 + (mean_old - mean_new) ** 2) / (2.0 * std_new ** 2)
                     - 0.5, dim=-1)


class PPO:
    def __init__(self, model, ppo_cfg, learning_rate):
        self.model = model
        self.cfg = ppo_cfg
        self.learning_rate = learning_rate
        self.optimizer = torch.optim.Adam(model.parameters(), lr=learning_rate)

    def update(self, rollout, generator, train_actor):
        """One PPO update; returns its statistics. With train_actor False only the critic learns."""
        cfg = self.cfg
        model = self.model
        obs = rollout.obs.flatten(0, 1)
        actions = rollout.actions.flatten(0, 1)
        old_log_probs = rollout.log_probs.flatten(0, 1)
        old_means = rollout.means.flatten(0, 1)
        old_values = rollout.values.flatten(0, 1)
        returns = rollout.returns.flatten(0, 1)
        advantages = rollout.advantages.flatten(0, 1)
        advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
        old_std = rollout.std
        count = obs.shape[0]
        stats = {"surrogate": 0.0, "value_loss": 0.0, "entropy": 0.0, "kl": 0.0, "clip_fraction": 0.0}
        batches = 0
        for _ in range(cfg["epochs"]):
            order = torch.randperm(count, generator=generator)
            for batch in order.chunk(cfg["minibatches"]):
                value = model.value(obs[batch])
                clipped = old_values[batch] + (value - old_values[batch]).clamp(-cfg["clip"], cfg["clip"])
                value_loss = torch.max((value - returns[batch]) ** 2, (clipped - returns[batch]) ** 2).mean()
                loss = cfg["value_coef"] * value_loss
                if train_actor:
                    mean = model.action_mean(obs[batch])
                    std = model.log_std.exp()
                    dist = torch.distributions.Normal(mean, std)
                    log_prob = dist.log_prob(actions[batch]).sum(-1)
                    ratio = torch.exp(log_prob - old_log_probs[batch])
                    adv = advantages[batch]
                    surrogate = -torch.min(ratio * adv, ratio.clamp(1 - cfg["clip"], 1 + cfg["clip"]) * adv).mean()
                    entropy = dist.entropy().sum(-1).mean()
                    loss = loss + surrogate - cfg["entropy_coef"] * entropy
                    with torch.no_grad():
                        kl = gaussian_kl(old_means[batch], old_std, mean, std.expand_as(mean)).mean()
                        if cfg["schedule"] == "adaptive":
                            if kl > 2.0 * cfg["desired_kl"]:
                                self.learning_rate = max(cfg["min_learning_rate"], self.learning_rate / 1.5)
                            elif kl < cfg["desired_kl"] / 2.0:
                                self.learning_rate = min(cfg["max_learning_rate"], self.learning_rate * 1.5)
                            for group in self.optimizer.param_groups:
                                group["lr"] = self.learning_rate
                        stats["surrogate"] += float(surrogate)
                        stats["entropy"] += float(entropy)
                        stats["kl"] += float(kl)
                        stats["clip_fraction"] += float(((ratio - 1.0).abs() > cfg["clip"]).float().mean())
                self.optimizer.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(model.parameters(), cfg["max_grad_norm"])
                self.optimizer.step()
                stats["value_loss"] += float(value_loss)
                batches += 1
        stats = {k: v / batches for k, v in stats.items()}
        stats["learning_rate"] = self.learning_rate
        return stats

    def state_dict(self):
        return {"optimizer": self.optimizer.state_dict(), "learning_rate": self.learning_rate}

    def load_state_dict(self, state):
        self.optimizer.load_state_dict(state["optimizer"])
        self.learning_rate = state["learning_rate"]


def sample(model, obs, generator):
    """Stochastic actions for a rollout: (actions, log_probs, means, values, std)."""
    with torch.no_grad():
        mean = model.action_mean(obs)
        std = model.log_std.exp()
        actions = mean + std * torch.randn(mean.shape, generator=generator)
        log_probs = torch.distributions.Normal(mean, std).log_prob(actions).sum(-1)
        values = model.value(obs)
    return actions, log_probs, mean, values, std.clone()
