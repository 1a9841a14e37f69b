"""PPO training and warm starts for the optimiser (issue 4): not built yet."""
