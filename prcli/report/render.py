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

#: pixels per kitchen tile in rendered frames (the simulator's sprites are 15 px; 6x makes a 5-wide kitchen 450 px)
TILE_SCALE = 6
#: the simulator's hat colours, by agent index (``StateVisualizer``'s default ``player_colors``)
CHEF_COLOURS = ("blue", "green")


def overcooked_frame(game: Any, state: Hashable, scale: int = TILE_SCALE) -> np.ndarray:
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


def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)  # Pillow >= 10.1 with FreeType
    except (TypeError, OSError):  # pragma: no cover - older Pillow: the small bitmap font
        return ImageFont.load_default()


def label_chefs(img: Any, game: Any, state: Any, scale: int = TILE_SCALE) -> Any:
    """Draw each chef's agent name (``player_0`` ...) on a tag in the corner of its tile."""
    from PIL import ImageDraw

    draw, tile, font = ImageDraw.Draw(img), 15 * scale, _font(max(12, 2 * scale + 2))
    for i, chef in enumerate(getattr(state, "chefs", ())):
        x, y = chef.pos
        text = f"P{i}"
        left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
        box = (x * tile + 1, y * tile + 1, x * tile + right - left + 7, y * tile + bottom - top + 7)
        draw.rectangle(box, fill=CHEF_COLOURS[i % len(CHEF_COLOURS)], outline="white")
        draw.text((x * tile + 4 - left, y * tile + 4 - top), text, fill="white", font=font)
    return img


def annotate(frame: np.ndarray, lines: list[str], size: int = 16) -> Any:
    """The frame with a white text band above it (a PIL image), one line per entry, readable at 1:1."""
    from PIL import Image, ImageDraw

    img = Image.fromarray(frame) if isinstance(frame, np.ndarray) else frame
    font = _font(size)
    probe = ImageDraw.Draw(img)
    width = int(max([img.width, *(probe.textbbox((0, 0), line, font=font)[2] + 16 for line in lines)]))
    step = size + 8
    band = step * len(lines) + 10
    out = Image.new("RGB", (width, img.height + band), "white")
    out.paste(img, (0, band))
    draw = ImageDraw.Draw(out)
    for k, line in enumerate(lines):
        draw.text((8, 6 + step * k), line, fill="black", font=font)
    return out


def frame_lines(game: Game, t: int, rewards: np.ndarray, power: np.ndarray) -> list[str]:
    """The header of step ``t``: step, reward, return so far, and the step's ground-truth power on each agent."""
    names = game.agents
    legend = ", ".join(f"P{i} = {a} ({CHEF_COLOURS[i % 2]} hat)" for i, a in enumerate(names)) if game.is_kitchen else ""
    lines = [
        f"step {t + 1}/{game.horizon}    reward {rewards[t, 0]:g}    return so far {rewards[: t + 1, 0].sum():g}",
        f"power on {' / '.join(names)}:  " + " / ".join(f"{power[t, i]:.2f}" for i in range(len(names))),
    ]
    return [*lines, legend] if legend else lines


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
        from PIL import Image

        picture = Image.fromarray(frame_of(game, s))
        if game.is_kitchen:
            picture = label_chefs(picture, game, s)
        img = annotate(np.asarray(picture), frame_lines(game, t, rewards, power))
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
