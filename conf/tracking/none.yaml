# No tracking: the results folder alone (the default).
defaults:
  - schema
  - _self_
backend: none
