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
git_revision: 8db28a5ad7546baf97fea025c7b3f5ca0e3583db
cloned_from:
- condition: malinois/U0.300_c1D3.0e-03
  seed: 16
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.3
  stride_length: 1.448
  cost_of_transport: 0.14677302852029897
- condition: malinois/U0.425_c1D3.0e-03
  seed: 1
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.425
  stride_length: 1.618
  cost_of_transport: 0.2253663242416854
- condition: malinois/U0.550_c1D3.0e-03
  seed: 1
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.55
  stride_length: 1.7880000000000003
  cost_of_transport: 0.3060105892441621
- condition: malinois/U0.675_c1D3.0e-03
  seed: 2
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.675
  stride_length: 1.9580000000000002
  cost_of_transport: 0.3780122672406287
- condition: malinois/U0.800_c1D3.0e-03
  seed: 14
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.8
  stride_length: 2.128
  cost_of_transport: 0.3998015934017116
- condition: malinois/U0.925_c1D3.0e-03
  seed: 23
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 0.925
  stride_length: 2.298
  cost_of_transport: 0.41142259910273105
- condition: malinois/U1.050_c1D3.0e-03
  seed: 2
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.05
  stride_length: 2.468
  cost_of_transport: 0.4180034997763962
- condition: malinois/U1.175_c1D3.0e-03
  seed: 14
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.175
  stride_length: 2.638
  cost_of_transport: 0.42345445564279427
- condition: malinois/U1.300_c1D3.0e-03
  seed: 14
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.3
  stride_length: 2.8080000000000003
  cost_of_transport: 0.4341762881914504
- condition: malinois/U1.425_c1D3.0e-03
  seed: 18
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.425
  stride_length: 2.978
  cost_of_transport: 0.4405907983420132
- condition: malinois/U1.550_c1D3.0e-03
  seed: 9
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.55
  stride_length: 3.148
  cost_of_transport: 0.44980898460987795
- condition: malinois/U1.675_c1D3.0e-03
  seed: 6
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.675
  stride_length: 3.318
  cost_of_transport: 0.4601659675252047
- condition: malinois/U1.800_c1D3.0e-03
  seed: 2
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.4733814747372052
- condition: malinois/U1.925_c1D3.0e-03
  seed: 2
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 1.925
  stride_length: 3.6580000000000004
  cost_of_transport: 0.48315812360180344
- condition: malinois/U2.050_c1D3.0e-03
  seed: 22
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.05
  stride_length: 3.828
  cost_of_transport: 0.4955675883438902
- condition: malinois/U2.175_c1D3.0e-03
  seed: 2
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.175
  stride_length: 3.998
  cost_of_transport: 0.5238028142911648
- condition: malinois/U2.300_c1D3.0e-03
  seed: 3
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.3
  stride_length: 4.168
  cost_of_transport: 0.5249710509446819
- condition: malinois/U2.425_c1D3.0e-03
  seed: 9
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.425
  stride_length: 4.338
  cost_of_transport: 0.5493067763897128
- condition: malinois/U2.550_c1D3.0e-03
  seed: 12
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.55
  stride_length: 4.508
  cost_of_transport: 0.5550231352811417
- condition: malinois/U2.675_c1D3.0e-03
  seed: 9
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.675
  stride_length: 4.678
  cost_of_transport: 0.5633498596300617
- condition: malinois/U2.800_c1D3.0e-03
  seed: 18
  fore_mass: 0.63
  hind_leg_length: 1.01
  fore_leg_length: 0.92
  speed: 2.8
  stride_length: 4.848
  cost_of_transport: 0.5766677770451047
- condition: mF0.6693_lH0.8649_lF0.8295_U0.5000_c1D3.0e-03
  seed: 1
  fore_mass: 0.669307
  hind_leg_length: 0.864883
  fore_leg_length: 0.829457
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.3199201349286024
- condition: mF0.6434_lH0.8820_lF0.8788_U0.5000_c1D3.0e-03
  seed: 1
  fore_mass: 0.64344
  hind_leg_length: 0.882002
  fore_leg_length: 0.878817
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.2953497877494744
- condition: mF0.6886_lH1.0726_lF0.7200_U0.5000_c1D3.0e-03
  seed: 1
  fore_mass: 0.688626
  hind_leg_length: 1.072644
  fore_leg_length: 0.719966
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.404467330694015
- condition: mF0.5887_lH0.8069_lF1.0499_U0.5000_c1D3.0e-03
  seed: 0
  fore_mass: 0.588717
  hind_leg_length: 0.806905
  fore_leg_length: 1.04988
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.2649396515300361
- condition: mF0.6089_lH0.9862_lF0.8431_U0.5000_c1D3.0e-03
  seed: 2
  fore_mass: 0.608924
  hind_leg_length: 0.986241
  fore_leg_length: 0.843078
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.3054423886537261
- condition: mF0.6592_lH0.9176_lF0.7638_U0.5000_c1D3.0e-03
  seed: 4
  fore_mass: 0.659206
  hind_leg_length: 0.917631
  fore_leg_length: 0.763811
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.3639727448185043
- condition: mF0.5631_lH1.0091_lF0.9613_U0.5000_c1D3.0e-03
  seed: 0
  fore_mass: 0.56313
  hind_leg_length: 1.009149
  fore_leg_length: 0.961261
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.2597869094162182
- condition: mF0.5852_lH1.0374_lF0.9779_U0.5000_c1D3.0e-03
  seed: 0
  fore_mass: 0.58517
  hind_leg_length: 1.037352
  fore_leg_length: 0.977935
  speed: 0.5
  stride_length: 1.7200000000000002
  cost_of_transport: 0.25137335863641685
- condition: mF0.6693_lH0.8649_lF0.8295_U1.8000_c1D3.0e-03
  seed: 4
  fore_mass: 0.669307
  hind_leg_length: 0.864883
  fore_leg_length: 0.829457
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.5513826769125798
- condition: mF0.6434_lH0.8820_lF0.8788_U1.8000_c1D3.0e-03
  seed: 1
  fore_mass: 0.64344
  hind_leg_length: 0.882002
  fore_leg_length: 0.878817
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.5108333039732742
- condition: mF0.6886_lH1.0726_lF0.7200_U1.8000_c1D3.0e-03
  seed: 2
  fore_mass: 0.688626
  hind_leg_length: 1.072644
  fore_leg_length: 0.719966
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.585943077044277
- condition: mF0.5887_lH0.8069_lF1.0499_U1.8000_c1D3.0e-03
  seed: 0
  fore_mass: 0.588717
  hind_leg_length: 0.806905
  fore_leg_length: 1.04988
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.4785828557639973
- condition: mF0.6089_lH0.9862_lF0.8431_U1.8000_c1D3.0e-03
  seed: 3
  fore_mass: 0.608924
  hind_leg_length: 0.986241
  fore_leg_length: 0.843078
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.5043564300173173
- condition: mF0.6592_lH0.9176_lF0.7638_U1.8000_c1D3.0e-03
  seed: 3
  fore_mass: 0.659206
  hind_leg_length: 0.917631
  fore_leg_length: 0.763811
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.5608738110595938
- condition: mF0.5631_lH1.0091_lF0.9613_U1.8000_c1D3.0e-03
  seed: 3
  fore_mass: 0.56313
  hind_leg_length: 1.009149
  fore_leg_length: 0.961261
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.45811298718561944
- condition: mF0.5852_lH1.0374_lF0.9779_U1.8000_c1D3.0e-03
  seed: 4
  fore_mass: 0.58517
  hind_leg_length: 1.037352
  fore_leg_length: 0.977935
  speed: 1.8
  stride_length: 3.4880000000000004
  cost_of_transport: 0.4505732504063623
clone_settings:
  episodes: 4
  action_noise: 0.1
  epochs: 2000
  learning_rate: 0.001
  proposal_std: 0.1
  seed: 0
clone_mean_squared_error: 0.0006645698449574411
clone_samples: 618
