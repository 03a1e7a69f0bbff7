version: 1
defaults: &defaults
  family: kitchen
tasks:
  - <<: *defaults
    instruction: Put the apple in the fridge.
