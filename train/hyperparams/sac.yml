# SAC hyperparameters keyed by env id, in the RL Zoo's format (rl_zoo3): read by
#   python -m rl_zoo3.train --algo sac --env ID --gym-packages quadgym \
#       -conf train/hyperparams/sac.yml
# (`quadgym train` runs PPO only). The env kwargs are the PPO entries' (ppo.yml) for the same
# id, so that both algorithms learn the same reward.

# The per-step env as a stabilisation task around the preset's optimum (v1). Measured with
# these settings, seed 0 only (150 k steps, 21-22 min on one core; 10 seeded mean-action
# episodes): Labrador 20 strides in 10 of 10 episodes at 0.985 of the speed (8 of 10 with
# every stride within 5 %), cost of transport 0.92 (optimality gap 2.1), trots and
# asymmetric strides; Dalmatian 10 of 10, every stride within 5 %, 0.48 (gap 2.5), singlefoot.
# SAC keeps the gait but not yet the cost at this budget; PPO (ppo.yml) gets within 1.05-1.5.
quadgym/Quadruped-Labrador-v1: &quadruped_v1
  n_timesteps: 150000
  policy: MlpPolicy
  n_envs: 1
  env_kwargs:
    healthy_reward: 20.0
    speed_weight: 200.0
    cost_weight: 5.0
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  train_freq: 8
  gradient_steps: 8
  gamma: 0.99
  tau: 0.005
  ent_coef: auto_0.1
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-2.0)"

quadgym/Quadruped-Dalmatian-v1: *quadruped_v1
