"""``prcli render``: an episode as PNG frames and a GIF, each frame annotated with ground-truth power.

Frames come from the simulator's own ``StateVisualizer`` (Overcooked kitchens); the annotation is
the step's 1-step adversarial power on each agent from :func:`prcli.evaluate.rollout.episode_power`
(the Fig. 3b view of a high-power time step), plus the step's team reward.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Hashable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.evaluate.rollout import episode_power
from prcli.exact.power import Aggregate
from prcli.games.actors import Actor
from prcli.games.base import Game
from prcli.io import atomic_write, atomic_write_json


def overcooked_frame(game: Any, state: Hashable, scale: int = 4) -> np.ndarray:
    """RGB ``(H, W, 3)`` picture of a kitchen state via the simulator's ``StateVisualizer``."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless pygame
    import pygame
    from overcooked.visualization.state_visualizer import StateVisualizer

    vis = StateVisualizer(tile_size=15 * scale, is_rendering_hud=False, is_rendering_cooking_timer=True)
    surface = vis.render_state(game.to_sim(state), grid=game.mdp.terrain_mtx)
    return np.asarray(pygame.surfarray.array3d(surface)).transpose(1, 0, 2).copy()


def frame_of(game: Game, state: Hashable) -> np.ndarray:
    """A picture of ``state``, or ``PrcliError`` for games without a renderer."""
    if game.is_kitchen:
        return overcooked_frame(game, state)
    raise PrcliError(f"game {game.name!r} has no renderer; `prcli render` draws the Overcooked kitchens")


def annotate(frame: np.ndarray, lines: list[str]) -> Any:
    """The frame with a text band above it (a PIL image)."""
    from PIL import Image, ImageDraw

    img = Image.fromarray(frame)
    band = 14 * len(lines) + 6
    out = Image.new("RGB", (max(img.width, 260), img.height + band), "white")
    out.paste(img, (0, band))
    draw = ImageDraw.Draw(out)
    for k, line in enumerate(lines):
        draw.text((4, 3 + 14 * k), line, fill="black")
    return out


def _saver(img: Any, **kwargs: Any) -> Callable[[Path], None]:
    def save(tmp: Path) -> None:
        img.save(tmp, **kwargs)

    return save


def render_episode(
    game: Game,
    actors: Mapping[int, Actor],
    out_dir: Path,
    *,
    aggregate: Aggregate = "mean",
    seed: int = 0,
    fps: int = 4,
) -> dict[str, Any]:
    """Write ``frame_XXX.png`` per step, ``episode.gif`` and ``power.json`` into ``out_dir``."""
    states, rewards, _, power = episode_power(game, actors, np.random.default_rng(seed), aggregate=aggregate)
    if not states:
        raise PrcliError(f"{game.name}: the episode has no steps to render")
    frame_of(game, states[0])  # fail before writing anything
    out_dir.mkdir(parents=True, exist_ok=True)
    images = []
    for t, s in enumerate(states):
        lines = [
            f"t={t}  reward {rewards[t, 0]:g}  return so far {rewards[: t + 1, 0].sum():g}",
            "power on " + "  ".join(f"{a}: {power[t, i]:.1f}" for i, a in enumerate(game.agents)),
        ]
        img = annotate(frame_of(game, s), lines)
        atomic_write(out_dir / f"frame_{t:03d}.png", _saver(img, format="PNG"))
        images.append(img)
    gif = _saver(images[0], format="GIF", save_all=True, append_images=images[1:], duration=1000 // fps, loop=0)
    atomic_write(out_dir / "episode.gif", gif)
    peak = int(power.sum(axis=1).argmax())
    summary = {
        "game": game.name,
        "steps": len(states),
        "task_return": float(rewards[:, 0].sum()),
        "power_total": {a: float(power[:, i].sum()) for i, a in enumerate(game.agents)},
        "power_per_step": {a: [round(float(x), 6) for x in power[:, i]] for i, a in enumerate(game.agents)},
        "peak_power_step": peak,
        "peak_state": game.state_label(states[peak]),
    }
    atomic_write_json(out_dir / "power.json", summary)
    return summary
