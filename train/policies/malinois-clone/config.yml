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
git_revision: 7c0f792ddf8de25a8b0ada0fa6917cde0f667e6d
cloned_from:
- condition: malinois/U0.425_c1D3.0e-03/policy
  seed: 2
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.425
  stride_length: 1.618
  cost_of_transport: 0.21991748732201488
- condition: malinois/U0.675_c1D3.0e-03/random
  seed: 1
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.675
  stride_length: 1.9580000000000002
  cost_of_transport: 0.36795510379250873
- condition: malinois/U0.925_c1D3.0e-03/policy
  seed: 3
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.925
  stride_length: 2.298
  cost_of_transport: 0.4069517113815576
- condition: malinois/U1.175_c1D3.0e-03/continuation
  seed: 0
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.175
  stride_length: 2.638
  cost_of_transport: 0.421186832221996
- condition: malinois/U1.425_c1D3.0e-03/random
  seed: 3
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.425
  stride_length: 2.978
  cost_of_transport: 0.43899623989918324
- condition: malinois/U1.675_c1D3.0e-03/random
  seed: 32
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.675
  stride_length: 3.318
  cost_of_transport: 0.4595184437822578
- condition: malinois/U1.925_c1D3.0e-03/random
  seed: 55
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.925
  stride_length: 3.6580000000000004
  cost_of_transport: 0.4828023148723859
- condition: malinois/U2.175_c1D3.0e-03/continuation
  seed: 0
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.175
  stride_length: 3.998
  cost_of_transport: 0.5086645272102929
- condition: malinois/U2.425_c1D3.0e-03/templates
  seed: 0
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.425
  stride_length: 4.338
  cost_of_transport: 0.5348974612306064
- condition: malinois/U2.675_c1D3.0e-03/policy
  seed: 0
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.675
  stride_length: 4.678
  cost_of_transport: 0.5657309139280805
clone_settings:
  episodes: 4
  action_noise: 0.1
  epochs: 2000
  learning_rate: 0.001
  proposal_std: 0.1
  seed: 0
clone_mean_squared_error: 4.926106703351252e-05
clone_samples: 192
