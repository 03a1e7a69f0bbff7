# baseline-plus: baseline with lera-flow's richer prompts of our own (worked recovery examples,
# key facts, the failed action named, temperature 0), kept so that what they add over
# the official prompts' information (pipelines/baseline.yaml) can be measured.
name: baseline-plus
description: One-step replanning with the image (the paper's Baseline), with lera-flow's richer prompts
action_schema: tabletop
stages:
  replan:
    uses: replan_with_image_plus
    inputs:
      image: input.image
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
      key_facts: input.key_facts
      observation: input.observation
      available_actions: input.plus_actions
      examples: input.examples
output: replan.output
