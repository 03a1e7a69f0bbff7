"""The agent: execute -> check -> replan loop and episode records.

``episode.run_episode(EpisodeSettings) -> EpisodeRecord`` runs one scenario;
``loop.Agent`` is the loop itself, ``checker.Checker`` the (imperfect) checker,
``records`` the versioned JSON records.
"""
