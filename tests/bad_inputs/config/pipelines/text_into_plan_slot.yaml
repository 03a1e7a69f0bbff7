name: text-into-plan
stages:
  explain:
    uses: explain
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
  replan:
    uses: replan
    inputs:
      instruction: input.instruction
      plan: explain.output
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
