# rl-zoo3 hyperparameters for PackIceNavigation-v0 (to a goal line through pack ice), SAC.
#   python -m rl_zoo3.train --algo sac --env PackIceNavigation-v0 --gym-packages iceship_env \
#       --conf-file hyperparams/navigation_sac.yml -n 200000
# Dict observation (state + ice map): MultiInputPolicy (the map flattened). Long episodes
# (~550-1100 control steps to the goal): gamma 0.99 with a large replay buffer; one env (the
# env is the cost). See docs/navigation.md.
PackIceNavigation-v0:
  n_timesteps: !!float 2e5
  policy: 'MultiInputPolicy'
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  env_kwargs:
    preset: moderate
  learning_rate: !!float 3e-4
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  gamma: 0.99
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[256, 256])"
