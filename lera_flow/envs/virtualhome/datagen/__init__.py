"""Build-time generators of the VirtualHome data files; nothing here runs in an episode.

``python -m lera_flow.envs.virtualhome.datagen.chaos`` rewrites ``data/chaos_v1.json`` and
``python -m lera_flow.envs.virtualhome.datagen.eai_variants`` ``data/eai_chaos_v1.json``
(``--check`` compares bytes); both need eai-eval.
"""
