name: self-cycle
stages:
  replan:
    uses: replan_plus
    inputs:
      instruction: input.instruction
      plan: replan.output
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
