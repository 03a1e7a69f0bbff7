# LERa (paper Sec. III-B): Look at the image, Explain the failure, Replan.
name: lera
description: Look, Explain, Replan - the full method (paper Sec. III-B)
action_schema: tabletop
stages:
  look:
    uses: look
    model: ${model}
    inputs:
      image: input.image
      instruction: input.instruction
      failed_action: input.failed_action
      plan: input.remaining_plan
      key_facts: input.key_facts
      observation: input.observation
  explain:
    uses: explain
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
  replan:
    uses: replan
    inputs:
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
