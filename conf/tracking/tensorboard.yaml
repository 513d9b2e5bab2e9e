# Each run's curves as a TensorBoard run, live: tensorboard --logdir <out>/tensorboard
# (pip install 'shepherd-rl[tensorboard]').
defaults:
  - schema
  - _self_
backend: tensorboard
