name: dangling
stages:
  explain:
    uses: explain
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
  replan:
    uses: replan
    inputs:
      explanation: explian.output
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
