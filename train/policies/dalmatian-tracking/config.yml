env_id: quadgym/QuadrupedTracking-Dalmatian-v0
seed: 1
total_timesteps: 1500000
n_envs: 8
env_kwargs:
  healthy_reward: 20.0
  speed_weight: 200.0
  cost_weight: 5.0
ppo:
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 64
    - 64
    activation_fn: Tanh
    log_std_init: -1.0
normalize:
  norm_obs: true
  norm_reward: true
  gamma: 0.99
eval_freq: 50000
n_eval_episodes: 2
checkpoint_freq: 100000
git_revision: 6f9c3556541532ed82cf8e570c72700db7311988+dirty
versions:
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  mujoco: 4.0.1
  gymnasium: 1.4.0
