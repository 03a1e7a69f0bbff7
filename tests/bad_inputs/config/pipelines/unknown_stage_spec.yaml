name: unknown-spec
stages:
  look:
    uses: lok
    inputs:
      image: input.image
  replan:
    uses: replan_plus
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
