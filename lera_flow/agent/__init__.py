"""The agent: execute -> check -> replan loop and episode records.

``episode.run_episode(identity, env, replanning, agent=...)`` runs one scenario;
``lease`` lets concurrent episodes share one environment;
``loop.Agent`` is the loop itself, ``checker.Checker`` the (imperfect) checker,
``records`` the versioned JSON records.
"""
