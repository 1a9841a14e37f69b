env_id: quadgym/Footfall-Malinois-v0
seed: 1
total_timesteps: 300000
n_envs: 4
env_kwargs:
  healthy_reward: 3.0
  speed_weight: 30.0
  speed_range:
  - 0.4
  - 1.2
ppo:
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.5
  gae_lambda: 0.9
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
  gamma: 0.5
eval_freq: 4000
n_eval_episodes: 1
checkpoint_freq: 10000
git_revision: 01cdb7904ae7d38fef89295da7047602e03f300c
versions:
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  mujoco: 4.0.1
  gymnasium: 1.4.0
