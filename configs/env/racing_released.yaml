# The racing task as the authors' released code ran it: the capped forward term, a new action
# every cycle, 2000 cycles. Use: parallel_env(task="racing",
# config_path="env/racing_released.yaml"). Keys not given keep the code defaults.
action_repeat: 1
max_steps: 2000
reward:
  variant: released
