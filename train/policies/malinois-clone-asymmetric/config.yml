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
git_revision: bb97d5e7d75333e4c33e7b25cbabef8a98a59c6a
cloned_from:
- condition: malinois/U0.425_c1D3.0e-03
  seed: 42
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.425
  stride_length: 1.618
  cost_of_transport: 0.24306751923605438
- condition: malinois/U0.675_c1D3.0e-03
  seed: 15
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.675
  stride_length: 1.9580000000000002
  cost_of_transport: 0.374431395833014
- condition: malinois/U0.925_c1D3.0e-03
  seed: 48
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.925
  stride_length: 2.298
  cost_of_transport: 0.4151494348663153
- condition: malinois/U1.175_c1D3.0e-03
  seed: 52
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.175
  stride_length: 2.638
  cost_of_transport: 0.42604404277650615
- condition: malinois/U1.675_c1D3.0e-03
  seed: 54
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.675
  stride_length: 3.318
  cost_of_transport: 0.4601928271852406
- condition: malinois/U1.925_c1D3.0e-03
  seed: 28
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.925
  stride_length: 3.6580000000000004
  cost_of_transport: 0.5707181840439122
- condition: malinois/U2.175_c1D3.0e-03
  seed: 24
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.175
  stride_length: 3.998
  cost_of_transport: 0.5285363104837504
- condition: malinois/U2.425_c1D3.0e-03
  seed: 26
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.425
  stride_length: 4.338
  cost_of_transport: 0.5370712507056871
- condition: malinois/U2.675_c1D3.0e-03
  seed: 33
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.675
  stride_length: 4.678
  cost_of_transport: 0.5703003877474444
clone_settings:
  episodes: 4
  action_noise: 0.1
  epochs: 2000
  learning_rate: 0.001
  proposal_std: 0.1
  seed: 0
clone_mean_squared_error: 5.209752998780459e-06
clone_samples: 113
