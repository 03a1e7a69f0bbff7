version: 1
tasks:
  - instruction: Put the apple in the fridge.
    plan: ["[WALK] <fridge> (10)"
    goals: [{id: 10, state: CLOSED}]
