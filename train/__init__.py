"""PPO policies of the footfall-pattern env, their warm starts of the optimiser, comparisons."""
