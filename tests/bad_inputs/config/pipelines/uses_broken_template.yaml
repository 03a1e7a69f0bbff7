name: uses-broken-template
stages:
  ask:
    uses: template_missing_variable
    inputs:
      instruction: input.instruction
      plan: input.remaining_plan
  replan:
    uses: replan_plus
    inputs:
      explanation: ask.output
      instruction: input.instruction
      plan: input.remaining_plan
      available_actions: input.available_actions
      examples: input.examples
output: replan.output
