# era-plus: era with lera-flow's richer prompts of our own (worked recovery examples,
# key facts, the failed action named, temperature 0), kept so that what they add over
# the official prompts' information (pipelines/era.yaml) can be measured.
name: era-plus
description: Explain, then Replan, text only (ablation without Look), with lera-flow's richer prompts
action_schema: tabletop
stages:
  explain:
    uses: explain_plus
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      failed_action: input.failed_action
  replan:
    uses: replan_plus
    inputs:
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_actions
      available_actions: input.plus_actions
      examples: input.examples
output: replan.output
