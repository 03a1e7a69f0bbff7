name: reasks-text
stages:
  explain:
    uses: explain_plus
    reasks: 3
    inputs:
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
