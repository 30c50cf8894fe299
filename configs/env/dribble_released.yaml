# The dribble task as the authors' released code ran it: the released reward, each action held
# for 3 cycles (0.06 s), 5000 steps. Use: parallel_env(task="dribble",
# config_path="env/dribble_released.yaml"). Keys not given keep the code defaults.
action_repeat: 3
max_steps: 5000
reward:
  variant: released
