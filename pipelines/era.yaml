# ERa (paper Sec. IV, ablation): no image anywhere. As in the official ERa
# configuration (images_to_use 0 with all three stages), Look still runs, on
# text only, and Explain and Replan read its output.
name: era
description: Explain, then Replan, text only (ablation without the image)
action_schema: tabletop
stages:
  look:
    uses: look
    model: ${model}
    inputs:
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
