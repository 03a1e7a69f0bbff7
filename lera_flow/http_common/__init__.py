"""HTTP pieces both lera-flow servers share (``serve`` and ``serve-env``), below both.

Bearer tokens (``auth``), what a server admits (``admission``), the status and body of
each error (``error_status``, ``error_body``), FastAPI handlers (``responses``) and the
SIGTERM drain (``shutdown``). FastAPI is imported only by the modules that need it.
"""
