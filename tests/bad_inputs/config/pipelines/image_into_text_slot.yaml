name: image-into-text
stages:
  replan:
    uses: replan_plus
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      scene: input.image
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
