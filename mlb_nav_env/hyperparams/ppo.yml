# RL Zoo hyperparameters (rl_zoo3 --conf-file) for the mlb-nav-env environments.
# MLBWarehouse-v0: the settings of the shipped policy (policies/ppo_mlb_warehouse.zip,
# mlb-nav train's defaults): 4 envs x 512 steps per update, 128 x 128 MLPs, 1M steps.
MLBWarehouse-v0:
  n_envs: 4
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[128, 128])"

# The dynamic, partially known warehouse (10 moving agents, 4 pallets, replanning, 32
# lidar rays): slower steps and a longer horizon; the same network.
MLBWarehouseDynamic-v0:
  n_envs: 4
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[128, 128])"
