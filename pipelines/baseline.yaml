# Baseline (paper Sec. IV): one Replan-style call that also gets the image,
# without intermediate reasoning steps.
name: baseline
description: One-step replanning with the image (the paper's Baseline)
action_schema: tabletop
stages:
  replan:
    uses: replan_with_image
    inputs:
      image: input.image
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
      key_facts: input.key_facts
      observation: input.observation
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
