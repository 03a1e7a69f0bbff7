# Look (paper Sec. III-C) with the information the official LERa prompt carries
# (AmpiroMax/LERa, llserver/llserver/prompts/prompts_openai.py): the goal, the
# actions of the current plan already carried out, the whole current plan (its
# first action failed; the paper says "only the first step", the code sends all),
# the environment's hint of what can go wrong, and the camera frame(s). It asks
# for a detailed description of the objects, the arm and the gripper. ERa calls
# it with no image at all, as the official ERa configuration does.
name: look
description: Describe the objects, the arm and the gripper after a failure
inputs:
  instruction: {kind: text, description: the goal the robot was given}
  plan: {kind: plan, description: "the current plan; its first action is the one that failed"}
  executed:
    kind: plan
    required: false
    description: the actions of the current plan carried out before the failure
  failure_hints:
    kind: text
    required: false
    description: what can go wrong during execution, from the action schema
  image: {kind: image, required: false, description: the camera frame after the failure}
  images: {kind: images, required: false, description: "the last camera frames, oldest first"}
  observation:
    kind: text
    required: false
    description: the environment's text observation, where it has one (e.g. VirtualHome's graph)
output: text
template: look.j2
# the official calls send max_tokens 1000 and leave the temperature to the provider
decoding: {temperature: null, max_tokens: 1000}
