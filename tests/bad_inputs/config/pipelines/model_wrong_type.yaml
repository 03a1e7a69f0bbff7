name: wrong-type
stages:
  replan:
    uses: replan_plus
    model: 42
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
