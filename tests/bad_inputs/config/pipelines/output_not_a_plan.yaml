name: text-output
stages:
  explain:
    uses: explain_plus
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
output: explain.output
