# LERa with a frame history: Look sees the last four frames (one is taken after
# every executed action, so: the scene after each of the last three actions, and
# now), like the official 4-image configurations (images_to_use 4). Those take
# every 29th frame of an 8 fps simulation video instead (docs/fidelity.md).
name: lera-4frames
description: LERa whose Look sees the last four frames
action_schema: tabletop
frames: {count: 4, stride: 1}
stages:
  look:
    uses: look
    model: ${model}
    inputs:
      images: input.images
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      observation: input.observation
  explain:
    uses: explain
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.explain_failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
  replan:
    uses: replan
    inputs:
      scene: look.output
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
      format_examples: input.format_examples
output: replan.output
