# replan_with_image_plus: lera-flow's own, richer replan_with_image stage (used by the *-plus pipelines); replan_with_image.yaml carries
# the official LERa prompt's information instead.
# Baseline (paper Sec. IV): one Replan-style call that also gets the camera
# image and the key facts, with no intermediate Look or Explain reasoning.
name: replan_with_image_plus
description: One-step replanning from the camera image, in the exact action format
inputs:
  image: {kind: image, description: the camera frame taken when the action failed}
  instruction: {kind: text, description: the task the robot was given}
  plan: {kind: plan, description: the old plan from the failed action on}
  available_actions: {kind: text, description: "the actions with descriptions, from the action schema"}
  examples: {kind: text, description: "few-shot examples of the answer format, from the action schema"}
  failed_action:
    kind: action
    required: false
    description: the action the checker reported as failed
  executed:
    kind: plan
    required: false
    description: the actions already carried out successfully
  key_facts:
    kind: text
    required: false
    description: a few facts about the environment, from the action schema
  observation:
    kind: text
    required: false
    description: the environment's text observation, where it has one
output: plan
template: replan_with_image_plus.j2
decoding: {temperature: 0.0, max_tokens: 300}
reasks: 2
reask_template: |-
  Your previous answer could not be parsed as a plan: {{ error }}
  Answer again with only the plan, written exactly like the examples, and nothing else.
