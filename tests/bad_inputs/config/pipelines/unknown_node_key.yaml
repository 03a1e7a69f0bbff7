name: typo
stages:
  replan:
    usse: replan
    inputs:
      instruction: input.instruction
output: replan.output
