# lera-plus: lera with lera-flow's richer prompts of our own (worked recovery examples,
# key facts, the failed action named, temperature 0), kept so that what they add over
# the official prompts' information (pipelines/lera.yaml) can be measured.
name: lera-plus
description: Look, Explain, Replan - the full method (paper Sec. III-B), with lera-flow's richer prompts
action_schema: tabletop
stages:
  look:
    uses: look_plus
    model: ${model}
    inputs:
      image: input.image
      instruction: input.instruction
      failed_action: input.failed_action
      plan: input.remaining_plan
      key_facts: input.key_facts
      observation: input.observation
  explain:
    uses: explain_plus
    inputs:
      scene: look.output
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
