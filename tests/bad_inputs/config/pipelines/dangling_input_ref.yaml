name: dangling-input
stages:
  look:
    uses: look_plus
    inputs:
      image: input.imgae
      instruction: input.instruction
      failed_action: input.failed_action
  replan:
    uses: replan_plus
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
