name: hot
stages:
  replan:
    uses: replan_plus
    decoding:
      temperature: 5
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
