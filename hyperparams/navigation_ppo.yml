# rl-zoo3 hyperparameters for PackIceNavigation-v0 (to a goal line through pack ice), PPO.
#   python -m rl_zoo3.train --algo ppo --env PackIceNavigation-v0 --gym-packages iceship_env \
#       --conf-file hyperparams/navigation_ppo.yml --vec-env subproc -n 200000
# Dict observation (state + ice map): MultiInputPolicy (the map flattened). Episodes run
# ~550-1100 control steps to the goal (1500 at most): a long horizon, gamma 0.995; the
# default preset; 2 envs on two cores. See docs/navigation.md.
PackIceNavigation-v0:
  n_timesteps: !!float 2e5
  policy: 'MultiInputPolicy'
  n_envs: 2
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  env_kwargs:
    preset: moderate
  n_steps: 1024
  batch_size: 128
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128])"
