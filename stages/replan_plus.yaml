# replan_plus: lera-flow's own, richer replan stage (used by the *-plus pipelines); replan.yaml carries
# the official LERa prompt's information instead.
# Replan (paper Sec. III-C): strict output. Few-shot examples fix the format;
# it lists the available actions with their descriptions (from the action
# schema), the old plan and the previous stage's output, and returns only the
# new plan. Optional slots let the ablations (Ra, ERa, LRa) reuse it.
name: replan_plus
description: Write the corrected plan in the exact action format, nothing else
inputs:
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
  scene:
    kind: text
    required: false
    description: a Look stage's scene description (LRa)
  explanation:
    kind: text
    required: false
    description: an Explain stage's corrected plan with reasons (LERa, ERa)
output: plan
template: replan_plus.j2
decoding: {temperature: 0.0, max_tokens: 300}
reasks: 2
reask_template: |-
  Your previous answer could not be parsed as a plan: {{ error }}
  Answer again with only the plan, written exactly like the examples, and nothing else.
