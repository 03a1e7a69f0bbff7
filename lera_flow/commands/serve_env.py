"""``lera-flow serve-env ENV``: serve a registered environment over the remote-env protocol.

The reference server for ``lera-flow run --env remote --env-opt url=...``:
``--env-opt`` configures the environment served, each client gets its own
instance (a session, reclaimed when its client stops renewing it:
``--session-lease``), the token and loopback rules are those of
``lera-flow serve``, and SIGTERM drains it. Needs the ``[serve]`` extra.
"""

from __future__ import annotations

import argparse

from lera_flow.errors import UsageError


def main(args: argparse.Namespace) -> int:
    from lera_flow.http_common.auth import check_exposure, load_token
    from lera_flow.service import require_serve_extra

    require_serve_extra()
    if args.env == "remote":
        raise UsageError("serve-env remote would serve a client of itself; name the environment to serve")
    if args.max_sessions < 1:
        raise UsageError(f"--max-sessions must be at least 1 (got {args.max_sessions})")
    if not 0 < args.session_idle_timeout < float("inf"):
        raise UsageError(f"--session-idle-timeout must be a positive number of seconds (got {args.session_idle_timeout})")
    if not 0 < args.session_lease <= 3600:
        raise UsageError(f"--session-lease must be between 0 and 3600 s (got {args.session_lease})")
    if not 0 < args.shutdown_timeout <= 3600:
        raise UsageError(f"--shutdown-timeout must be between 0 and 3600 s (got {args.shutdown_timeout})")
    token = load_token(args.token_file)
    check_exposure(args.host, token, "serve-env")
    from lera_flow.envs import get_entry
    from lera_flow.envs.remote.server import create_env_app, info_of
    from lera_flow.http_common.shutdown import serve_app

    entry = get_entry(args.env)
    options = entry.options_from(args.env_options)
    app = create_env_app(lambda: entry.build(options), info_of(entry), token=token,
                         max_sessions=args.max_sessions, idle_timeout_s=args.session_idle_timeout,
                         lease_s=args.session_lease)

    return serve_app(
        app, command="serve-env", host=args.host, port=args.port, gate=app.state.gate,
        shutdown_timeout_s=args.shutdown_timeout, token_required=token is not None,
        details=lambda url: f"serving {entry.name}; run against it with: "
                            f"lera-flow run --env remote --env-opt url={url}",
    )
