version: 1
tasks: &tasks
  - instruction: Put the apple in the fridge.
    plan: *tasks
