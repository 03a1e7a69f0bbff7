name: broken
stages:
  replan:
    uses: replan_plus
    inputs: {instruction: input.instruction, plan: input.remaining_plan
output: replan.output
