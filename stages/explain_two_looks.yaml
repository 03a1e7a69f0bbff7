# explain_two_looks: Explain (explain.yaml) reading two scene descriptions, e.g.
# from two Look stages with different prompts or models (pipelines/lera-two-looks.yaml).
name: explain_two_looks
description: Suggest a fix and propose a new plan from two descriptions of the scene
inputs:
  instruction: {kind: text, description: the goal the robot was given}
  plan: {kind: plan, description: "the current plan; its first action is the one that failed"}
  available_actions: {kind: text, description: "what each action does, from the action schema"}
  scene:
    kind: text
    required: false
    description: the first Look stage's description of the scene
  second_scene:
    kind: text
    required: false
    description: a second Look stage's description of the same scene
  executed:
    kind: plan
    required: false
    description: the actions of the current plan carried out before the failure
  failure_hints:
    kind: text
    required: false
    description: what can go wrong during execution, from the action schema
  rules:
    kind: text
    required: false
    description: rules of thumb for plans, from the action schema
  action_calls:
    kind: text
    required: false
    description: every action written out with every object it can take
output: text
template: explain_two_looks.j2
decoding: {temperature: null, max_tokens: 1000}
