# LERa (paper Sec. III-B): Look at the image, Explain the failure, Replan. The
# prompts carry the official LERa prompts' information (docs/fidelity.md):
# Look sees the whole current plan, and Replan also reads the Look output.
name: lera
description: Look, Explain, Replan - the full method (paper Sec. III-B)
action_schema: tabletop
stages:
  look:
    uses: look
    model: ${model}
    inputs:
      image: input.image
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
