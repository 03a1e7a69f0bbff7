name: undeclared-slot
stages:
  look:
    uses: look_plus
    inputs:
      image: input.image
      instruction: input.instruction
      failed_action: input.failed_action
  explain:
    uses: explain_plus
    inputs:
      sceen: look.output
      instruction: input.instruction
      plan: input.remaining_plan
  replan:
    uses: replan_plus
    inputs:
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
