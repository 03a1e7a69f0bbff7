name: tabs
stages:
  replan:
	uses: replan
output: replan.output
