# Replan (paper Sec. III-C) with the information the official LERa prompt
# carries: strict output, only the new plan as a list of actions. It reads the
# drop hint, the action descriptions, the rules of thumb, the Look output and
# the Explain output (sections that stay empty when the pipeline has no such
# stage, as in the official LRa and Ra), the answer format with example
# answers, the actions of the current plan carried out, the current plan,
# every available action spelled out and the goal.
name: replan
description: Write the new plan as a list of actions, nothing else
inputs:
  instruction: {kind: text, description: the goal the robot was given}
  plan: {kind: plan, description: "the current plan; its first action is the one that failed"}
  available_actions: {kind: text, description: "what each action does, from the action schema"}
  format_examples: {kind: text, description: "example answers (plans), from the action schema"}
  scene:
    kind: text
    required: false
    description: the Look stage's description of the scene (LERa, LRa, ERa)
  explanation:
    kind: text
    required: false
    description: the Explain stage's ideas and plan (LERa, ERa)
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
output: plan
template: replan.j2
decoding: {temperature: null, max_tokens: 1000}
# the official runner stops at a plan it cannot use; lera-flow re-asks (see docs/fidelity.md)
reasks: 2
reask_template: |-
  Your previous answer could not be read as a plan: {{ error }}
  Answer again with the new plan only, a list of actions written like the example answers.
