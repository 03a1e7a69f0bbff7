# Ra with self-consistency: the Replan stage draws 5 answers (5 calls, each its own
# cache entry) and the most frequent plan goes on (ties: the first drawn).
# Compare it with `ra` at the same model: benchmarks/voting.py.
name: ra-vote
description: Replan only, text only; 5 samples and a majority vote
action_schema: tabletop
stages:
  replan:
    uses: replan
    samples: 5
    vote: majority
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
      executed: input.executed_in_plan
      failure_hints: input.failure_hints
      rules: input.rules
      available_actions: input.available_actions
      action_calls: input.action_calls
      format_examples: input.format_examples
output: replan.output
