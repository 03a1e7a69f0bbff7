# Ra (paper Sec. IV, ablation): Replan alone, from text. As in the official code,
# its Look and Explain sections stay empty.
name: ra
description: Replan only, text only (ablation without Look and Explain)
action_schema: tabletop
stages:
  replan:
    uses: replan
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
      format_examples: input.format_examples
output: replan.output
