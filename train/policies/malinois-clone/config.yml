env_id: quadgym/FootfallAsymmetric-Malinois-v0
seed: 0
total_timesteps: 300000
n_envs: 4
env_kwargs:
  healthy_reward: 3.0
  speed_weight: 30.0
  speed_range:
  - 0.3
  - 2.8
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
git_revision: 0ba46d4e048176253928b5022472d81d74ac58d2
cloned_from:
- condition: malinois/U0.425_c1D3.0e-03
  seed: 1
  speed: 0.425
  cost_of_transport: 0.2253663242416854
- condition: malinois/U0.675_c1D3.0e-03
  seed: 2
  speed: 0.675
  cost_of_transport: 0.3780122672406287
- condition: malinois/U0.925_c1D3.0e-03
  seed: 23
  speed: 0.925
  cost_of_transport: 0.41142259910273105
- condition: malinois/U1.175_c1D3.0e-03
  seed: 14
  speed: 1.175
  cost_of_transport: 0.42345445564279427
- condition: malinois/U1.425_c1D3.0e-03
  seed: 18
  speed: 1.425
  cost_of_transport: 0.4405907983420132
- condition: malinois/U1.675_c1D3.0e-03
  seed: 6
  speed: 1.675
  cost_of_transport: 0.4601659675252047
- condition: malinois/U1.925_c1D3.0e-03
  seed: 2
  speed: 1.925
  cost_of_transport: 0.48315812360180344
- condition: malinois/U2.175_c1D3.0e-03
  seed: 2
  speed: 2.175
  cost_of_transport: 0.5238028142911648
- condition: malinois/U2.425_c1D3.0e-03
  seed: 9
  speed: 2.425
  cost_of_transport: 0.5493067763897128
- condition: malinois/U2.675_c1D3.0e-03
  seed: 9
  speed: 2.675
  cost_of_transport: 0.5633498596300617
clone_settings:
  episodes: 4
  action_noise: 0.1
  epochs: 2000
  learning_rate: 0.001
  proposal_std: 0.1
  seed: 0
clone_mean_squared_error: 1.7106216546380892e-05
clone_samples: 150
