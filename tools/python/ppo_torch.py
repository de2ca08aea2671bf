#!/usr/bin/python3
"""PPO with an LSTM policy in PyTorch against colonsim.VecEnv (CleanRL style,
one file).

Usage: PYTHONPATH=build/python /usr/bin/python3 tools/python/ppo_torch.py
           --out runs/py/ppo_c0 [--colons C0] [--minutes 14] [options below]

The policy is colonsim's network (tools/torch_reference.py, via
colonsim.torch_policy): conv(16, 8x8/4) -> conv(32, 4x4/2) -> dense 128 ->
LSTM 128 -> three 3-way action heads and a value. Every update collects
num_steps steps of each env, computes GAE (a truncated episode is bootstrapped
from its final observation's value), and runs update_epochs passes of
clipped-PPO over minibatches of whole env sequences, the LSTM replayed from
the state the rollout started in and zeroed at episode starts.

Writes OUT/learning_curve.csv (one row per update: the mean return and length
of the episodes that ended in it and of the last 20 episodes, the rollout's
mean step reward, losses; row 0 is the random policy on the same envs) and OUT/policy.ckpt, a colonsim
checkpoint `colonsim eval --controller policy:OUT/policy.ckpt` runs. The
real CT colons are a test set: train on C0..C3 or generated colons only.
"""
import argparse
import csv
import os
import time

import numpy as np
import torch
import torch.nn.functional as F

import colonsim
from colonsim import torch_policy


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a = p.add_argument
    a("--out", required=True, help="run folder")
    a("--colons", default="C0", help="training colons, comma-separated (never the CT colons)")
    a("--seed", type=int, default=1, help="run seed (envs, net init, sampling)")
    a("--minutes", type=float, default=14.0, help="wall-clock budget; the run stops after the update that passes it")
    a("--total-steps", type=int, default=2_000_000, help="env steps, whichever comes first")
    a("--num-envs", type=int, default=4, help="envs stepped together")
    a("--threads", type=int, default=2, help="VecEnv threads (one per core)")
    a("--torch-threads", type=int, default=1,
      help="torch's threads: 1, as its OpenMP threads spin against the env threads on a busy 2-core machine")
    a("--horizon-steps", type=int, default=500,
      help="episode length limit for this short run (paper: 10000); more episodes per minute")
    a("--num-steps", type=int, default=64, help="steps per env per update (ML-Agents time_horizon)")
    a("--minibatch-envs", type=int, default=1, help="env sequences per minibatch (64 steps each: batch 64, paper)")
    a("--update-epochs", type=int, default=4, help="passes over the rollout (paper)")
    a("--lr", type=float, default=3e-4, help="Adam step, decayed linearly over the budget (paper)")
    a("--gamma", type=float, default=0.99, help="discount (paper)")
    a("--gae-lambda", type=float, default=0.95, help="GAE lambda (ML-Agents)")
    a("--clip-coef", type=float, default=0.2, help="PPO ratio and value clip (paper)")
    a("--ent-coef", type=float, default=0.01, help="entropy bonus beta (paper)")
    a("--vf-coef", type=float, default=0.5, help="value loss weight (ML-Agents)")
    a("--max-grad-norm", type=float, default=0.5, help="global gradient-norm clip (CleanRL)")
    a("--random-steps", type=int, default=1500, help="steps per env of the random policy for the baseline row")
    return p.parse_args()


def sample(logits, generator):
    """Per branch a sampled action, with the joint log-probability and entropy."""
    dist = [torch.distributions.Categorical(logits=b) for b in logits.view(-1, 3, 3).unbind(1)]
    if generator is None:
        actions = torch.stack([d.sample() for d in dist], 1)
    else:
        actions = torch.stack([torch.multinomial(d.probs, 1, generator=generator).squeeze(1) for d in dist], 1)
    return actions, evaluate_actions(logits, actions)[0]


def evaluate_actions(logits, actions):
    logp = F.log_softmax(logits.view(-1, 3, 3), -1)
    lp = logp.gather(2, actions.long().unsqueeze(2)).squeeze(2).sum(1)
    entropy = -(logp.exp() * logp).sum(-1).sum(1)
    return lp, entropy


class EpisodeTracker:
    """Returns and lengths of the episodes that end, env by env."""

    def __init__(self, n):
        self.ret, self.len = np.zeros(n), np.zeros(n, int)
        self.done_returns, self.done_lengths, self.done_progress = [], [], []

    def add(self, rewards, dones, infos):
        self.ret += rewards
        self.len += 1
        for i in np.flatnonzero(dones):
            self.done_returns.append(self.ret[i])
            self.done_lengths.append(self.len[i])
            self.done_progress.append(infos["final_info"][i]["max_progress"])
            self.ret[i], self.len[i] = 0, 0

    def take(self):
        out = (self.done_returns, self.done_lengths, self.done_progress)
        self.done_returns, self.done_lengths, self.done_progress = [], [], []
        return out


def random_baseline(vec, steps, seed):
    """The random policy on the same envs: its episodes and mean step reward."""
    rng = np.random.default_rng(seed)
    tracker, rewards = EpisodeTracker(vec.num_envs), []
    vec.reset(seed=seed + 1000)
    for _ in range(steps):
        _, r, term, trunc, infos = vec.step(rng.integers(0, 3, (vec.num_envs, 3)))
        tracker.add(r, term | trunc, infos)
        rewards.append(r.mean())
    return tracker.take(), float(np.mean(rewards))


class Rollout:
    """One update's experience, [T, N, ...]."""

    def __init__(self, t, n, size):
        self.obs = np.zeros((t, n, size, size, 3), np.uint8)
        self.starts = torch.zeros(t, n, dtype=torch.bool)
        self.actions = torch.zeros(t, n, 3, dtype=torch.long)
        self.logprobs, self.values = torch.zeros(t, n), torch.zeros(t, n)
        self.rewards, self.dones = torch.zeros(t, n), torch.zeros(t, n)  # rewards with truncation bootstraps
        self.env_rewards = torch.zeros(t, n)  # as the env gave them


def collect(net, vec, ro, state, next_obs, next_start, tracker, gen, gamma):
    """num_steps steps of every env; returns the state after them."""
    h, c = state
    for t in range(ro.obs.shape[0]):
        ro.obs[t] = next_obs
        ro.starts[t] = next_start
        keep = (~next_start).float()[:, None]
        h, c = h * keep, c * keep
        with torch.no_grad():
            logits, value, h_new, c_new = net.step(next_obs, h, c)
            actions, logprob = sample(logits, gen)
        obs, env_rewards, term, trunc, infos = vec.step(actions.numpy())
        done = term | trunc
        tracker.add(env_rewards, done, infos)
        rewards = torch.tensor(env_rewards, dtype=torch.float32)
        ro.env_rewards[t] = rewards
        for i in np.flatnonzero(trunc):  # the time limit cut it: bootstrap from where it stood
            with torch.no_grad():
                _, v, _, _ = net.step(infos["final_observation"][i][None], h_new[i:i + 1], c_new[i:i + 1])
            rewards[i] += gamma * v[0]
        ro.actions[t], ro.logprobs[t], ro.values[t] = actions, logprob, value
        ro.rewards[t], ro.dones[t] = rewards, torch.as_tensor(done, dtype=torch.float32)
        next_obs = obs.copy()
        next_start = torch.as_tensor(done.copy())
        h, c = h_new, c_new
    return (h, c), next_obs, next_start


def advantages(net, ro, state, next_obs, next_start, gamma, lam):
    """GAE over the rollout, bootstrapped from the next observation."""
    h, c = state
    keep = (~next_start).float()[:, None]
    with torch.no_grad():
        _, next_value, _, _ = net.step(next_obs, h * keep, c * keep)
    t_max = ro.rewards.shape[0]
    adv = torch.zeros_like(ro.rewards)
    last = torch.zeros_like(next_value)
    for t in reversed(range(t_max)):
        value_next = next_value if t == t_max - 1 else ro.values[t + 1]
        nonterminal = 1.0 - ro.dones[t]
        delta = ro.rewards[t] + gamma * value_next * nonterminal - ro.values[t]
        last = delta + gamma * lam * nonterminal * last
        adv[t] = last
    return adv, adv + ro.values


def update(net, opt, ro, state0, adv, returns, args, lr):
    """update_epochs passes of clipped PPO over minibatches of env sequences."""
    for g in opt.param_groups:
        g["lr"] = lr
    t_len, n = ro.rewards.shape
    stats = []
    for _ in range(args.update_epochs):
        for envs in torch.randperm(n).split(args.minibatch_envs):
            e = envs.numpy()
            b = len(e)
            obs = ro.obs[:, e].transpose(1, 0, 2, 3, 4).reshape(b * t_len, *ro.obs.shape[2:])
            flat = lambda x: x[:, e].transpose(0, 1).reshape(b * t_len, *x.shape[2:])
            starts = flat(ro.starts)
            logits, value = net(obs, state0[0][e], state0[1][e], torch.ones(b * t_len, dtype=torch.bool),
                                starts, None, b, t_len)
            new_lp, entropy = evaluate_actions(logits, flat(ro.actions))
            mb_adv = flat(adv)
            mb_adv = (mb_adv - mb_adv.mean()) / (mb_adv.std() + 1e-8)
            ratio = (new_lp - flat(ro.logprobs)).exp()
            pg = torch.max(-mb_adv * ratio, -mb_adv * ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)).mean()
            old_v, ret = flat(ro.values), flat(returns)
            v_clipped = old_v + (value - old_v).clamp(-args.clip_coef, args.clip_coef)
            v_loss = 0.5 * torch.max((value - ret) ** 2, (v_clipped - ret) ** 2).mean()
            loss = pg - args.ent_coef * entropy.mean() + args.vf_coef * v_loss
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), args.max_grad_norm)
            opt.step()
            stats.append((pg.item(), v_loss.item(), entropy.mean().item()))
    return np.mean(stats, 0)


def row(update_k, steps, wall_s, episodes, step_reward, losses=(np.nan,) * 3, recent=None):
    returns, lengths, progress = episodes
    mean = lambda x: float(np.mean(x)) if len(x) else np.nan
    if recent is not None:
        recent.extend(returns)
        del recent[:-20]
    return {"update": update_k, "env_steps": steps, "wall_s": round(wall_s, 1), "episodes": len(returns),
            "mean_episode_return": mean(returns), "mean_return_last20": mean(recent if recent is not None else returns),
            "mean_episode_length": mean(lengths),
            "mean_episode_progress": mean(progress), "mean_step_reward": step_reward,
            "policy_loss": losses[0], "value_loss": losses[1], "entropy": losses[2]}


def main():
    args = parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(args.torch_threads)
    torch.manual_seed(args.seed)
    gen = torch.Generator().manual_seed(args.seed)
    config = {"env": {"horizon_steps": args.horizon_steps}}
    vec = colonsim.VecEnv(args.colons, num_envs=args.num_envs, threads=args.threads, seed=args.seed, config=config)
    net = torch_policy.make_net()
    opt = torch.optim.Adam(net.parameters(), lr=args.lr, eps=1e-5)
    rows = [row(0, 0, 0.0, *random_baseline(vec, args.random_steps, args.seed))]
    print(f"random policy: {rows[0]}", flush=True)
    t0 = time.time()
    curve = open(os.path.join(args.out, "learning_curve.csv"), "w", newline="")
    writer = csv.DictWriter(curve, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerow(rows[0])
    ro = Rollout(args.num_steps, args.num_envs, vec.single_observation_space.shape[0])
    obs, _ = vec.reset(seed=args.seed)
    next_obs, next_start = obs.copy(), torch.ones(args.num_envs, dtype=torch.bool)
    state = (torch.zeros(args.num_envs, 128), torch.zeros(args.num_envs, 128))
    tracker, steps, k, recent = EpisodeTracker(args.num_envs), 0, 0, []
    budget_s = 60 * args.minutes
    while steps < args.total_steps and time.time() - t0 < budget_s:
        k += 1
        frac = min(1.0, max((time.time() - t0) / budget_s, steps / args.total_steps))
        state0 = (state[0] * (~next_start).float()[:, None], state[1] * (~next_start).float()[:, None])
        state, next_obs, next_start = collect(net, vec, ro, state, next_obs, next_start, tracker, gen, args.gamma)
        steps += args.num_steps * args.num_envs
        adv, returns = advantages(net, ro, state, next_obs, next_start, args.gamma, args.gae_lambda)
        losses = update(net, opt, ro, state0, adv, returns, args, args.lr * (1 - frac))
        r = row(k, steps, time.time() - t0, tracker.take(), float(ro.env_rewards.mean()), losses, recent)
        writer.writerow(r)
        curve.flush()
        if k % 10 == 0:
            print(f"update {k}: {r}", flush=True)
    curve.close()
    path = os.path.join(args.out, "policy.ckpt")
    torch_policy.save_checkpoint(net, path)
    print(f"ppo_torch: {steps} env steps in {time.time() - t0:.0f} s -> {path}", flush=True)


if __name__ == "__main__":
    main()
