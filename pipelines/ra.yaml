# Ra (paper Sec. IV, ablation): Replan alone, from text.
name: ra
description: Replan only, text only (ablation without Look and Explain)
action_schema: tabletop
stages:
  replan:
    uses: replan
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
