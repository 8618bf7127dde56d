"""Legible kitchen frames (issue 14.8): a larger scale, chef labels and a spaced header with the step's power."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from PIL import Image

from prcli.games import load_game
from prcli.games.overcooked.scripted import scripted_actors
from prcli.report.render import CHEF_COLOURS, TILE_SCALE, frame_lines, render_episode


def test_kitchen_frames_are_large_labelled_and_headed(tmp_path: Path) -> None:
    game = load_game("close_pot_far_pot")
    summary = render_episode(game, scripted_actors(game, "one_shared"), tmp_path)
    frame = Image.open(tmp_path / "frame_000.png").convert("RGB")
    cols = len(game.mdp.terrain_mtx[0])
    assert TILE_SCALE >= 6 and frame.width >= 15 * TILE_SCALE * cols >= 360  # was 260 px wide
    state = game.initial_state()
    band = frame.height - 15 * TILE_SCALE * len(game.mdp.terrain_mtx)
    for i, chef in enumerate(state.chefs):  # a tag in the hat colour in the corner of each chef's tile
        x, y = chef.pos
        px = np.asarray(frame)[band + y * 15 * TILE_SCALE + 3, x * 15 * TILE_SCALE + 3]
        assert tuple(px) == {"blue": (0, 0, 255), "green": (0, 128, 0)}[CHEF_COLOURS[i]], (i, tuple(px))
    power = np.array([summary["power_per_step"][a] for a in game.agents]).T
    rewards = np.zeros((summary["steps"], 2))
    lines = frame_lines(game, 4, rewards, power)
    assert lines[0].startswith("step 5/105") and "return so far 0" in lines[0]
    assert lines[1].startswith("power on player_0 / player_1:")
    assert "P0 = player_0 (blue hat)" in lines[2] and "P1 = player_1 (green hat)" in lines[2]
    assert json.loads((tmp_path / "power.json").read_text())["steps"] == 105


def test_coin_division_figures_explain_ties_and_actions_and_labels_do_not_overlap(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import matplotlib.pyplot as plt

    from prcli.exact.solve import solve
    from prcli.report import payoff_plots

    figs = []
    monkeypatch.setattr(payoff_plots.plt, "close", figs.append)
    game = load_game("coin_division")
    payoff_plots.plot_payoffs(solve(game, [0.0], ego="P0"), tmp_path, game)
    assert len(figs) == 2
    for fig in figs:
        notes = " ".join(t.get_text() for t in fig.texts)
        assert "P0's action c0-c1-c2-c3-c4-c5: c_k of the 5 coins go to bin k" in notes and "{P1,P2,P3}" in notes
        assert "(+N tied)" in notes and "same task value and power" in notes
    pareto = figs[1].axes[0]
    renderer = figs[1].canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in pareto.texts]
    assert len(boxes) >= 10 and any("tied" in t.get_text() for t in pareto.texts)
    overlaps = [(i, j) for i in range(len(boxes)) for j in range(i) if boxes[i].overlaps(boxes[j])]
    assert overlaps == []
    monkeypatch.undo()
    for fig in figs:
        plt.close(fig)
