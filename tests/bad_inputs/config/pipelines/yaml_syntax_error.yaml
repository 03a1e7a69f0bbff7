name: broken
stages:
  replan:
    uses: replan
    inputs: {instruction: input.instruction, plan: input.remaining_plan
output: replan.output
