"""Ground truth for trained or scripted policies: the branch engine, rollouts, evaluation, fault stress, kitchen strategies."""
