# The paper's Baseline with the information the official baseline prompt carries
# (llserver/llserver/prompts/prompts_baseline.py): one Replan-style call that
# also gets the camera frame(s), with the drop hint, the action descriptions,
# the rules of thumb, the answer format and example answers, the actions of the
# current plan carried out, the current plan, every available action spelled
# out and the goal. No Look or Explain sections at all.
name: replan_with_image
description: One-step replanning from the camera frame, as a list of actions
inputs:
  instruction: {kind: text, description: the goal the robot was given}
  plan: {kind: plan, description: "the current plan; its first action is the one that failed"}
  available_actions: {kind: text, description: "what each action does, from the action schema"}
  format_examples: {kind: text, description: "example answers (plans), from the action schema"}
  image: {kind: image, required: false, description: the camera frame after the failure}
  images: {kind: images, required: false, description: "the last camera frames, oldest first"}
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
  observation:
    kind: text
    required: false
    description: the environment's text observation, where it has one (e.g. VirtualHome's graph)
output: plan
template: replan_with_image.j2
decoding: {temperature: null, max_tokens: 1000}
reasks: 2
reask_template: |-
  Your previous answer could not be read as a plan: {{ error }}
  Answer again with the new plan only, a list of actions written like the example answers.
