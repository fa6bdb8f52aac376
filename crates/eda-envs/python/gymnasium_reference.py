"""Gymnasium's own environments, driven from JSON, for eda-envs' equivalence test and benchmark.

Reads one JSON object from stdin.
  {"mode": "steps", "env": "Hopper-v5", "episodes": [{"qpos": [...], "qvel": [...], "actions": [[...], ...]}]}
    For each episode: reset, set the given state, step the actions (as float32, like
    action_space.sample()) until terminated or truncated. Prints
    {"episodes": [[{"obs": [...], "reward": r, "terminated": b, "truncated": b, "info": {...}}, ...]]}.
  {"mode": "bench", "env": "Hopper-v5", "steps": n, "seed": s}
    Steps seeded random actions n times (resetting at episode ends); prints {"steps_per_second": x}.
"""
import json
import sys
import time

import gymnasium
import numpy as np


def run_steps(request):
    env = gymnasium.make(request["env"])
    episodes = []
    for episode in request["episodes"]:
        env.reset(seed=0)
        env.unwrapped.set_state(np.array(episode["qpos"], dtype=np.float64), np.array(episode["qvel"], dtype=np.float64))
        steps = []
        for action in episode["actions"]:
            obs, reward, terminated, truncated, info = env.step(np.array(action, dtype=np.float32))
            steps.append({
                "obs": [float(x) for x in obs],
                "reward": float(reward),
                "terminated": bool(terminated),
                "truncated": bool(truncated),
                "info": {k: float(v) for k, v in info.items()},
            })
            if terminated or truncated:
                break
        episodes.append(steps)
    return {"episodes": episodes}


def run_bench(request):
    env = gymnasium.make(request["env"])
    env.reset(seed=request["seed"])
    env.action_space.seed(request["seed"])
    actions = [env.action_space.sample() for _ in range(request["steps"])]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return {"steps_per_second": request["steps"] / (time.perf_counter() - start)}


if __name__ == "__main__":
    request = json.load(sys.stdin)
    result = run_steps(request) if request["mode"] == "steps" else run_bench(request)
    json.dump(result, sys.stdout)
