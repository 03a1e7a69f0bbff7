name: cycle
stages:
  explain:
    uses: explain_plus
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      scene: replan.output
  replan:
    uses: replan_plus
    inputs:
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
