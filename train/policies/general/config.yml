env_id: quadgym/FootfallMorphology-v0
seed: 0
total_timesteps: 300000
n_envs: 4
env_kwargs:
  healthy_reward: 3.0
  speed_weight: 30.0
  stride_scale_range:
  - 0.7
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
git_revision: 1c3f21f831ca118aa25d1e06b481e8d718e53e1c
cloned_from:
- condition: malinois/U0.300_c1D3.0e-03/continuation
  seed: 1
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.3
  stride_length: 1.448
  cost_of_transport: 0.14636729613767763
- condition: malinois_mF0.669307_lH0.864883_lF0.829457/U0.500_c1D3.0e-03/policy
  seed: 2
  fore_mass: 0.669307
  hind_leg_length: 0.864883
  fore_leg_length: 0.829457
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.31549473759135505
- condition: malinois_mF0.64344_lH0.882002_lF0.878817/U0.500_c1D3.0e-03/policy
  seed: 2
  fore_mass: 0.64344
  hind_leg_length: 0.882002
  fore_leg_length: 0.878817
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.2878264250685317
- condition: malinois_mF0.688626_lH1.072644_lF0.719966/U0.500_c1D3.0e-03/continuation
  seed: 1
  fore_mass: 0.688626
  hind_leg_length: 1.072644
  fore_leg_length: 0.719966
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.4018346800863353
- condition: malinois_mF0.588717_lH0.806905_lF1.04988/U0.500_c1D3.0e-03/templates
  seed: 0
  fore_mass: 0.588717
  hind_leg_length: 0.806905
  fore_leg_length: 1.04988
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.2552172471713008
- condition: malinois_mF0.608924_lH0.986241_lF0.843078/U0.500_c1D3.0e-03/policy
  seed: 2
  fore_mass: 0.608924
  hind_leg_length: 0.986241
  fore_leg_length: 0.843078
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.29976432987953705
- condition: malinois_mF0.659206_lH0.917631_lF0.763811/U0.500_c1D3.0e-03/policy
  seed: 0
  fore_mass: 0.659206
  hind_leg_length: 0.917631
  fore_leg_length: 0.763811
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.3578842387216739
- condition: malinois_mF0.56313_lH1.009149_lF0.961261/U0.500_c1D3.0e-03/policy
  seed: 1
  fore_mass: 0.56313
  hind_leg_length: 1.009149
  fore_leg_length: 0.961261
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.24861855928492682
- condition: malinois_mF0.58517_lH1.037352_lF0.977935/U0.500_c1D3.0e-03/templates
  seed: 0
  fore_mass: 0.58517
  hind_leg_length: 1.037352
  fore_leg_length: 0.977935
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.24521263539764432
- condition: malinois/U0.550_c1D3.0e-03/policy
  seed: 0
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.55
  stride_length: 1.7880000000000003
  cost_of_transport: 0.3017347324701361
- condition: malinois/U0.800_c1D3.0e-03/templates
  seed: 1
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.8
  stride_length: 2.128
  cost_of_transport: 0.3957332445231988
- condition: malinois/U1.050_c1D3.0e-03/continuation
  seed: 3
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.05
  stride_length: 2.468
  cost_of_transport: 0.41363058487222426
- condition: malinois/U1.300_c1D3.0e-03/random
  seed: 20
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.3
  stride_length: 2.8080000000000003
  cost_of_transport: 0.42954958020301237
- condition: malinois/U1.550_c1D3.0e-03/random
  seed: 48
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.55
  stride_length: 3.148
  cost_of_transport: 0.4492036196140632
- condition: malinois/U1.800_c1D3.0e-03/random
  seed: 52
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.4712890710619892
- condition: malinois_mF0.669307_lH0.864883_lF0.829457/U1.800_c1D3.0e-03/templates
  seed: 0
  fore_mass: 0.669307
  hind_leg_length: 0.864883
  fore_leg_length: 0.829457
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.5350974924494865
- condition: malinois_mF0.64344_lH0.882002_lF0.878817/U1.800_c1D3.0e-03/random
  seed: 9
  fore_mass: 0.64344
  hind_leg_length: 0.882002
  fore_leg_length: 0.878817
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.5082000018522083
- condition: malinois_mF0.688626_lH1.072644_lF0.719966/U1.800_c1D3.0e-03/random
  seed: 4
  fore_mass: 0.688626
  hind_leg_length: 1.072644
  fore_leg_length: 0.719966
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.5802795695183673
- condition: malinois_mF0.588717_lH0.806905_lF1.04988/U1.800_c1D3.0e-03/random
  seed: 4
  fore_mass: 0.588717
  hind_leg_length: 0.806905
  fore_leg_length: 1.04988
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.47267307544306764
- condition: malinois_mF0.608924_lH0.986241_lF0.843078/U1.800_c1D3.0e-03/random
  seed: 10
  fore_mass: 0.608924
  hind_leg_length: 0.986241
  fore_leg_length: 0.843078
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.49862425307750546
- condition: malinois_mF0.659206_lH0.917631_lF0.763811/U1.800_c1D3.0e-03/random
  seed: 6
  fore_mass: 0.659206
  hind_leg_length: 0.917631
  fore_leg_length: 0.763811
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.556925915553802
- condition: malinois_mF0.56313_lH1.009149_lF0.961261/U1.800_c1D3.0e-03/templates
  seed: 4
  fore_mass: 0.56313
  hind_leg_length: 1.009149
  fore_leg_length: 0.961261
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.4520376702689104
- condition: malinois_mF0.58517_lH1.037352_lF0.977935/U1.800_c1D3.0e-03/templates
  seed: 4
  fore_mass: 0.58517
  hind_leg_length: 1.037352
  fore_leg_length: 0.977935
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.4448161393249603
- condition: malinois/U2.050_c1D3.0e-03/random
  seed: 75
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.05
  stride_length: 3.828
  cost_of_transport: 0.49587215127375606
- condition: malinois/U2.300_c1D3.0e-03/random
  seed: 20
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.3
  stride_length: 4.168
  cost_of_transport: 0.5204610398954985
- condition: malinois/U2.550_c1D3.0e-03/continuation
  seed: 1
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.55
  stride_length: 4.508
  cost_of_transport: 0.5482435903327709
- condition: malinois/U2.800_c1D3.0e-03/random
  seed: 18
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.8
  stride_length: 4.848
  cost_of_transport: 0.5817114594438738
clone_settings:
  episodes: 4
  action_noise: 0.1
  epochs: 2000
  learning_rate: 0.001
  proposal_std: 0.1
  seed: 0
clone_mean_squared_error: 0.00014432251919060946
clone_samples: 499
