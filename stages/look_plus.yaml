# look_plus: lera-flow's own, richer look stage (used by the *-plus pipelines); look.yaml carries
# the official LERa prompt's information instead.
# Look (paper Sec. III-C): the only stage that sees the camera image.
# It describes the scene and the agent (arm/gripper or hands), and lists possible reasons why
# the failed action failed. It gets a few key facts, the goal, the failed
# action and only the first action of the current plan (not the whole plan).
name: look_plus
description: Describe the scene and the arm, and list possible reasons for the failure
inputs:
  image: {kind: image, description: the camera frame taken when the action failed}
  instruction: {kind: text, description: the task the robot was given (the goal)}
  failed_action: {kind: action, description: the action the checker reported as failed}
  plan:
    kind: plan
    required: false
    description: the current plan; only its first action is shown
  key_facts:
    kind: text
    required: false
    description: a few facts about the environment, from the action schema
  observation:
    kind: text
    required: false
    description: the environment's text observation, where it has one (e.g. VirtualHome's graph)
output: text
template: look_plus.j2
decoding: {temperature: 0.0, max_tokens: 400}
