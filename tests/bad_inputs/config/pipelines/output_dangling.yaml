name: output-dangling
stages:
  replan:
    uses: replan_plus
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replna.output
