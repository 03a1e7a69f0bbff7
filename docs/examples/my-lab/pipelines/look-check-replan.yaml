# Look, then our own precondition check, then the shipped Replan stage.
# The stage `check_preconditions` is found in the sibling folder ../stages/.
name: look-check-replan
description: Look, check the failed action's preconditions, Replan
action_schema: tabletop
stages:
  look:
    uses: look
    inputs:
      image: input.image
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
  check:
    uses: check_preconditions
    model: ${model}
    inputs:
      scene: look.output
      failed_action: input.failed_action
      available_actions: input.available_actions
      rules: input.rules
  replan:
    uses: replan
    inputs:
      scene: look.output
      explanation: check.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      available_actions: input.available_actions
      action_calls: input.action_calls
      format_examples: input.format_examples
output: replan.output
