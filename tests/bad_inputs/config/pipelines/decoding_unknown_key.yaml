name: typo-decoding
stages:
  replan:
    uses: replan_plus
    decoding: {temprature: 0.2}
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
