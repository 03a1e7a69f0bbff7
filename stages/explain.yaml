# Explain (paper Sec. III-C) with the information the official LERa prompt
# carries: free text that suggests a fix and proposes a new plan, with a short
# reason for every action. It reads the Look output, the drop hint, the action
# descriptions, the rules of thumb, every available action spelled out, the
# actions of the current plan carried out, the current plan and the goal.
name: explain
description: Suggest a fix and propose a new plan, with a short reason for each action
inputs:
  instruction: {kind: text, description: the goal the robot was given}
  plan: {kind: plan, description: "the current plan; its first action is the one that failed"}
  available_actions: {kind: text, description: "what each action does, from the action schema"}
  scene:
    kind: text
    required: false
    description: the Look stage's description of the scene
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
template: explain.j2
decoding: {temperature: null, max_tokens: 1000}
