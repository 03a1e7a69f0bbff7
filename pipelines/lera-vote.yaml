# LERa whose Replan draws 5 answers (5 calls; Look and Explain run once) and keeps
# the most frequent plan that the action schema's validator accepts from the
# believed state (majority_valid; no valid one: the majority of all parsed ones).
name: lera-vote
description: Look, Explain, Replan; Replan draws 5 samples and a majority of the valid plans wins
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
  explain:
    uses: explain
    inputs:
      scene: look.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
  replan:
    uses: replan
    samples: 5
    vote: majority_valid
    inputs:
      scene: look.output
      explanation: explain.output
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
      format_examples: input.format_examples
output: replan.output
