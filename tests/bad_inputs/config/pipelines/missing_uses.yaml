name: missing
stages:
  replan:
    model: openai/gpt-4o
    inputs:
      instruction: input.instruction
output: replan.output
