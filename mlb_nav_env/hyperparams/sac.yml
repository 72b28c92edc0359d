# RL Zoo hyperparameters (rl_zoo3 --conf-file) for SAC on the mlb-nav-env environments;
# the settings of mlb-nav train --algo sac (its learning_starts for a 1M-step run).
MLBWarehouse-v0:
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[128, 128])"

MLBWarehouseDynamic-v0:
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[128, 128])"
