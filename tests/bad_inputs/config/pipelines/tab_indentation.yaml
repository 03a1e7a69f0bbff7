name: tabs
stages:
  replan:
	uses: replan_plus
output: replan.output
