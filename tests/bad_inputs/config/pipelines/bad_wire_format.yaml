name: bad-wire
stages:
  explain:
    uses: explain_plus
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
  replan:
    uses: replan_plus
    inputs:
      explanation: explain.out
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
