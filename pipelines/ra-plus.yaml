# ra-plus: ra with lera-flow's richer prompts of our own (worked recovery examples,
# key facts, the failed action named, temperature 0), kept so that what they add over
# the official prompts' information (pipelines/ra.yaml) can be measured.
name: ra-plus
description: Replan only, text only (ablation without Look and Explain), with lera-flow's richer prompts
action_schema: tabletop
stages:
  replan:
    uses: replan_plus
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
      available_actions: input.plus_actions
      examples: input.examples
output: replan.output
