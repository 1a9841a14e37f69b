# PPO hyperparameters keyed by env id, in the RL Zoo's format (rl_zoo3): read by
#   python -m rl_zoo3.train --algo ppo --env ID --gym-packages quadgym \
#       -conf train/hyperparams/ppo.yml
# and by `quadgym train --env ID` (train/config.py, which parses the strings below and never
# evaluates them). Per entry: n_timesteps, policy, n_envs, normalize (VecNormalize's
# arguments; its discount is the entry's gamma), env_kwargs (for gymnasium.make),
# policy_kwargs, and PPO's own arguments. The key quadgym_train at the end is no env id, so the
# zoo never reads it: it holds what only `quadgym train` uses.

quadgym/Quadruped-Labrador-v0: &quadruped
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 4
  # Survival must outweigh the cost of an untrained policy's jittery forces, or PPO learns to
  # fall early: healthy_reward 50 per stride (1 per step) against J_tot ~ 0.2-0.5 per stride
  # for a good gait (measured: with healthy_reward 1 the episodes shrank to one stride).
  env_kwargs:
    healthy_reward: 50.0
    speed_weight: 10.0
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.0)"

quadgym/Quadruped-Dalmatian-v0: *quadruped

quadgym/Quadruped-RidgebackMix-v0: *quadruped

quadgym/Quadruped-Malinois-v0: *quadruped

quadgym/QuadrupedSymmetric-Labrador-v0: *quadruped

quadgym/QuadrupedSymmetric-Dalmatian-v0: *quadruped

# The per-step env as the task of tracking the preset's optimum (feedforward + residual
# action, reference phase and speed error observed, resets along the stride). The reward
# terms are Quadruped-v0's; weights measured on 0.4-0.6 M-step runs at the Labrador: with its
# entry's (healthy_reward 50, speed_weight 10) PPO learned to survive 20 strides at 0.66 of the target
# speed and CoT 1.6 (survival outweighed speed and cost); with healthy_reward 20 per stride,
# speed_weight 200 (a 5 % speed error costs 0.5 per stride) and cost_weight 5 it holds the
# speed and the cost falls towards the optimum's. Measured with these settings (seeds 0, 1, 2;
# 6-7 min per run on one core; 10 seeded mean-action episodes each): at the Labrador every
# seed runs 20 strides in 10 of 10 episodes, every stride within 5 % of the target speed, at
# a cost of transport of 0.460-0.471 (optimality gap 1.05-1.07 to J_tot 0.4405), trots
# (seed 0: diagonal-sequence diagonal couplets); at the Dalmatian seeds 1 and 2 in 10 of 10
# and seed 0 in 9 of 10 (one fall in the first stride), 0.254-0.287 (gap 1.34-1.51 to
# 0.1904), singlefoot walks. Shipped: train/policies/labrador-tracking and dalmatian-tracking
# (seed 1).
quadgym/QuadrupedTracking-Labrador-v0: &quadruped_tracking
  n_timesteps: 1500000
  policy: MlpPolicy
  n_envs: 8
  env_kwargs:
    healthy_reward: 20.0
    speed_weight: 200.0
    cost_weight: 5.0
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.0)"

quadgym/QuadrupedTracking-Dalmatian-v0: *quadruped_tracking

# The footfall-pattern env: one step per stride, a 7-entry pattern per step. Rewards are per
# stride: J_tot ~ 0.3-0.5 for a steady gait, speed penalty 30 (s - 1)^2 and healthy_reward 3
# per stride survived. Measured on 40-60k-step runs: with healthy_reward 1 and speed weight 20
# PPO learned to fall in the first stride (a fall was cheaper than a stride off speed); with
# healthy_reward 10 it learned to survive its own exploration noise and ignored the cost (the
# Dalmatian drifted to trots and paces at J_tot 0.7-1.5); with 3 it walks at the Dalmatian.
# Speed weight 30 puts the optimum of cost (which scales with distance) plus speed penalty at
# s = 1 - J / 60, within 1 %. Near a contextual bandit, so a short horizon (gamma 0.5).
quadgym/Footfall-Labrador-v0: &footfall
  n_timesteps: 150000
  policy: MlpPolicy
  n_envs: 4
  env_kwargs:
    healthy_reward: 3.0
    speed_weight: 30.0
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.5
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.0)"

quadgym/Footfall-Dalmatian-v0: *footfall

# Speed-conditioned (U'_H in the observation): each episode draws its speed from the Malinois
# range that spans the paper's optimal walks (U'_H < 0.65) and trots (0.7-1.15, Fig 8).
# Seeds 0 and 1 trained: seed 1 (shipped) runs all 20 strides at every speed in the range,
# seed 0 fell at U'_H = 0.4; both trot from 0.7.
quadgym/Footfall-Malinois-v0:
  <<: *footfall
  n_timesteps: 300000
  env_kwargs:
    healthy_reward: 3.0
    speed_weight: 30.0
    speed_range: [0.4, 1.2]

# The footfall env of any gait (13-entry patterns: free lags, per-limb duty factors, one- or
# two-hump stance forces), speed-conditioned over the whole Malinois study range.
quadgym/FootfallAsymmetric-Malinois-v0:
  <<: *footfall
  n_timesteps: 300000
  env_kwargs:
    healthy_reward: 3.0
    speed_weight: 30.0
    speed_range: [0.3, 2.8]

# The same on a body drawn per episode (m'_F 0.55-0.70, l'_Hmax 0.80-1.10, l'_Fmax 0.70-1.05 and
# U'_H 0.3-2.8, the env's default ranges; D' = 1.04 + 1.36 U'_H): one proposer for any dog.
quadgym/FootfallMorphology-v0:
  <<: *footfall
  n_timesteps: 300000
  env_kwargs:
    healthy_reward: 3.0
    speed_weight: 30.0
    # D' = s (1.04 + 1.36 U'_H) with s in this range: the Dalmatian's, Labrador's and
    # Ridgeback mix's measured strides are 0.77-0.87 times the relation
    stride_scale_range: [0.7, 1.2]

# Only for `quadgym train`, per env id: evaluate every eval_freq env steps (summed over the
# envs) on n_eval_episodes episodes, checkpoint every checkpoint_freq env steps. The zoo's
# equivalents are its flags --eval-freq, --eval-episodes and --save-freq.
quadgym_train:
  quadgym/Quadruped-Labrador-v0: &quadruped_only
    eval_freq: 20000
    n_eval_episodes: 2
    checkpoint_freq: 50000
  quadgym/Quadruped-Dalmatian-v0: *quadruped_only
  quadgym/Quadruped-RidgebackMix-v0: *quadruped_only
  quadgym/Quadruped-Malinois-v0: *quadruped_only
  quadgym/QuadrupedSymmetric-Labrador-v0: *quadruped_only
  quadgym/QuadrupedSymmetric-Dalmatian-v0: *quadruped_only
  quadgym/QuadrupedTracking-Labrador-v0: &quadruped_tracking_only
    eval_freq: 50000
    n_eval_episodes: 2
    checkpoint_freq: 100000
  quadgym/QuadrupedTracking-Dalmatian-v0: *quadruped_tracking_only
  quadgym/Footfall-Labrador-v0: &footfall_only
    eval_freq: 4000
    n_eval_episodes: 1
    checkpoint_freq: 10000
  quadgym/Footfall-Dalmatian-v0: *footfall_only
  quadgym/Footfall-Malinois-v0: *footfall_only
  quadgym/FootfallAsymmetric-Malinois-v0: *footfall_only
  quadgym/FootfallMorphology-v0: *footfall_only
