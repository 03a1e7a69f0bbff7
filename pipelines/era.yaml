# ERa (paper Sec. IV, ablation): Explain from the textual failure signal, then
# Replan. No stage sees the image.
name: era
description: Explain, then Replan, text only (ablation without Look)
action_schema: tabletop
stages:
  explain:
    uses: explain
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
  replan:
    uses: replan
    inputs:
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
