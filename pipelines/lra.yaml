# LRa (paper Sec. IV, ablation): Look at the image, then Replan; no Explain. As in
# the official code, the Replan prompt keeps its Explain section, empty.
name: lra
description: Look, then Replan (ablation without Explain)
action_schema: tabletop
stages:
  look:
    uses: look
    model: ${model}
    inputs:
      image: input.image
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      observation: input.observation
  replan:
    uses: replan
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
      format_examples: input.format_examples
output: replan.output
