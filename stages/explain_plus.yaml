# explain_plus: lera-flow's own, richer explain stage (used by the *-plus pipelines); explain.yaml carries
# the official LERa prompt's information instead.
# Explain (paper Sec. III-C): free text, no format constraint. It reasons over
# the instruction, the current plan, the executed actions and (in LERa) the
# Look output, proposes a corrected plan and explains every step of it.
name: explain_plus
description: Reason about the failure and propose a corrected plan, explaining each step
inputs:
  instruction: {kind: text, description: the task the robot was given}
  plan: {kind: plan, description: the current plan from the failed action on}
  failed_action:
    kind: action
    required: false
    description: the action the checker reported as failed
  executed:
    kind: plan
    required: false
    description: the actions already carried out successfully
  scene:
    kind: text
    required: false
    description: the Look stage's scene description and failure reasons
output: text
template: explain_plus.j2
decoding: {temperature: 0.0, max_tokens: 800}
