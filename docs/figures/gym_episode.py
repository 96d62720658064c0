"""Draw docs/figures/gym-episode.png: one episode of gridcover/Coverage-v0, a random policy
beside PlannerPolicy("tracc"), from the environment's own ``render()`` frames.

    .venv/bin/python docs/figures/gym_episode.py
"""

from __future__ import annotations

from pathlib import Path

import gymnasium
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from gridcover.gym import ENV_ID, PlannerPolicy

OUT = Path(__file__).with_name("gym-episode.png")
KW = {"map": "gen:rooms:size=32", "sensor": "disc:2:los", "render_mode": "rgb_array"}


def main() -> None:
    frames = []
    env = gymnasium.make(ENV_ID, **KW)
    obs, info = env.reset(seed=7)
    env.action_space.seed(7)
    steps = 0
    total = 0.0
    for steps in range(1, 301):  # noqa: B007 - the count is shown
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += float(reward)
        if terminated or truncated:
            break
    frames.append((env.render(), f"random policy, {steps} steps\n"
                   f"coverage {info['coverage']:.0%}, return {total:.0f}"))  # fmt: skip
    env = gymnasium.make(ENV_ID, **KW)
    obs, info = env.reset(seed=7)
    policy = PlannerPolicy("tracc")
    policy.reset(obs, info)
    total = 0.0
    steps = 0
    while (action := policy(obs)) is not None:
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        steps += 1
        if steps == 150:
            frames.append((env.render(), f'PlannerPolicy("tracc"), {steps} steps\n'
                           f"coverage {info['coverage']:.0%}, return {total:.0f}"))  # fmt: skip
        if terminated or truncated:
            break
    frames.append((env.render(), f'PlannerPolicy("tracc"), {steps} steps: terminated\n'
                   f"coverage {info['coverage']:.0%}, return {total:.0f}"))  # fmt: skip
    fig, axes = plt.subplots(1, 3, figsize=(12, 5))
    for ax, (img, title) in zip(axes, frames, strict=True):
        ax.imshow(img, interpolation="nearest")
        ax.set_title(title, fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.text(
        0.5,
        0.02,
        "gridcover/Coverage-v0 on gen:rooms:size=32, reset(seed=7), sensor disc:2:los. Grey: "
        "unknown; white: sensed free; black: sensed obstacle; blue: visited; red: the agent",
        ha="center",
        fontsize=9,
    )
    fig.tight_layout(rect=(0, 0.05, 1, 0.93))
    fig.savefig(OUT, dpi=110)
    print(OUT)


if __name__ == "__main__":
    main()
