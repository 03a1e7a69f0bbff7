# Two Looks at the same frame with different prompts (the official `look` and
# lera-flow's `look_plus`; give one another model with
# --set stages.look_plus.model=...). Neither reads the other, so both calls are
# in flight at once; Explain reads both descriptions, Replan the first and Explain.
name: lera-two-looks
description: Two Looks side by side (official and plus prompts), one Explain reading both, Replan
action_schema: tabletop
stages:
  look:
    uses: look
    inputs:
      image: input.image
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      observation: input.observation
  look_plus:
    uses: look_plus
    inputs:
      image: input.image
      instruction: input.instruction
      failed_action: input.failed_action
      plan: input.remaining_plan
      key_facts: input.key_facts
      observation: input.observation
  explain:
    uses: explain_two_looks
    inputs:
      scene: look.output
      second_scene: look_plus.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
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
