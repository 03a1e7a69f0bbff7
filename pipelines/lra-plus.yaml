# lra-plus: lra with lera-flow's richer prompts of our own (worked recovery examples,
# key facts, the failed action named, temperature 0), kept so that what they add over
# the official prompts' information (pipelines/lra.yaml) can be measured.
name: lra-plus
description: Look, then Replan (ablation without Explain), with lera-flow's richer prompts
action_schema: tabletop
stages:
  look:
    uses: look_plus
    inputs:
      image: input.image
      instruction: input.instruction
      failed_action: input.failed_action
      plan: input.remaining_plan
      key_facts: input.key_facts
      observation: input.observation
  replan:
    uses: replan_plus
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
      available_actions: input.plus_actions
      examples: input.examples
output: replan.output
