"""Per-ego environments and the method hooks that SBPR and PRIM plug into them."""

from __future__ import annotations

from prcli.wrappers.ego_env import EgoEnv
from prcli.wrappers.ego_vec_env import ActionHook, EgoVecEnv, RewardHook, step_states
from prcli.wrappers.prim import PrimPowerReward
from prcli.wrappers.sbpr import SBPRAdversaryInjection

__all__ = ["ActionHook", "EgoEnv", "EgoVecEnv", "PrimPowerReward", "RewardHook", "SBPRAdversaryInjection", "step_states"]
