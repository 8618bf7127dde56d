"""Policy networks: SB3's MLP by default, and a small CNN features extractor for grid observations.

The paper's policy (Sec. 6) is convolutional layers, fully connected layers, a categorical actor
head and a linear value head; with ``network.arch: cnn`` SB3 builds exactly that around
:class:`GridCNN` (the heads are SB3's own).
"""

from __future__ import annotations

from typing import Any

import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from prcli.errors import PrcliError


class GridCNN(BaseFeaturesExtractor):
    """Conv layers over a channels-first grid ``(C, H, W)``, then one fully connected layer.

    Args:
        channels: output channels of each 3×3 conv layer (padding keeps the grid size).
        features_dim: size of the fully connected output fed to the actor and value heads.
    """

    def __init__(self, observation_space: spaces.Box, channels: tuple[int, ...] = (25, 25, 25), features_dim: int = 64) -> None:
        super().__init__(observation_space, features_dim)
        c_in = observation_space.shape[0]
        layers: list[nn.Module] = []
        for c_out in channels:
            layers += [nn.Conv2d(c_in, c_out, kernel_size=3, padding=1), nn.LeakyReLU()]
            c_in = c_out
        self.conv = nn.Sequential(*layers, nn.Flatten())
        with torch.no_grad():
            n_flat = self.conv(torch.zeros(1, *observation_space.shape)).shape[1]
        self.fc = nn.Sequential(nn.Linear(n_flat, features_dim), nn.LeakyReLU())

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.fc(self.conv(observations))  # type: ignore[no-any-return]


def policy_kwargs(arch: str, hidden: list[int], observation_space: spaces.Space[Any]) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` for a network config; rejects a CNN on non-grid observations."""
    if arch == "mlp":
        return {"net_arch": list(hidden)}
    shape = getattr(observation_space, "shape", None)
    if shape is None or len(shape) != 3:
        raise PrcliError(f"network.arch 'cnn' needs channels-first grid observations (C, H, W), got shape {shape}; use 'mlp'")
    return {"features_extractor_class": GridCNN, "net_arch": list(hidden), "normalize_images": False}
