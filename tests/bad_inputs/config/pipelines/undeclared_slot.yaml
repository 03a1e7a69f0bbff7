name: undeclared-slot
stages:
  look:
    uses: look
    inputs:
      image: input.image
      instruction: input.instruction
      failed_action: input.failed_action
  explain:
    uses: explain
    inputs:
      sceen: look.output
      instruction: input.instruction
      plan: input.remaining_plan
  replan:
    uses: replan
    inputs:
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
