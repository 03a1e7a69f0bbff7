# A stage of our own: before replanning, list the preconditions of the failed
# action and say for each whether the scene description shows it holds.
name: check_preconditions
description: For the failed action, list each precondition and whether the scene shows it holds
inputs:
  scene: {kind: text, description: the Look stage's description of the scene}
  failed_action: {kind: action, description: the action the checker reported as failed}
  available_actions: {kind: text, description: "what each action does, from the action schema"}
  rules: {kind: text, required: false, description: "rules of thumb for plans, from the action schema"}
output: text
template: check_preconditions.j2
decoding: {temperature: 0.0, max_tokens: 300}
max_output_chars: 4000
