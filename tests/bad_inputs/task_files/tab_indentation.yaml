version: 1
tasks:
  - instruction: Put the apple in the fridge.
	plan: []
