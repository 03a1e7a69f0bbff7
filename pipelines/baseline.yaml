# Baseline (paper Sec. IV): one Replan-style call that also gets the image, with
# the information of the official baseline prompt (no Look or Explain sections).
name: baseline
description: One-step replanning with the image (the paper's Baseline)
action_schema: tabletop
stages:
  replan:
    uses: replan_with_image
    inputs:
      image: input.image
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
      format_examples: input.format_examples
      observation: input.observation
output: replan.output
