# LRa (paper Sec. IV, ablation): Look at the image, then Replan; no Explain.
name: lra
description: Look, then Replan (ablation without Explain)
action_schema: tabletop
stages:
  look:
    uses: look
    inputs:
      image: input.image
      instruction: input.instruction
      failed_action: input.failed_action
      plan: input.remaining_plan
      key_facts: input.key_facts
      observation: input.observation
  replan:
    uses: replan
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
