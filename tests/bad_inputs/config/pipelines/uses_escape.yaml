name: uses_escape
action_schema: tabletop
stages:
  replan:
    uses: ../../../../stages/replan.yaml
    inputs: {instruction: input.instruction}
output: replan.output
