"""``lera-flow serve``: the replanning service for robots (``POST /v1/replan`` and friends).

Reads the token (``--token-file`` or ``$LERA_FLOW_TOKEN``), refuses a
non-loopback ``--host`` without one, validates every flag into
``ServiceSettings`` (a bad value names its flag), prints where it listens and
serves until SIGTERM/Ctrl-C drains it (exit 0); ``--workers N`` serves from N
processes sharing the limits (``service.workers``). Needs the ``[serve]`` extra.
"""

from __future__ import annotations

import argparse

from lera_flow.errors import UsageError
from lera_flow.router.settings import RouterSettings

FLAGS: dict[str, str] = {
    "host": "--host",
    "port": "--port",
    "default_pipeline": "--pipeline",
    "default_model": "--model",
    "allow_models": "--allow-model",
    "max_in_flight": "--max-in-flight",
    "request_timeout_s": "--request-timeout",
    "body_timeout_s": "--body-timeout",
    "max_request_bytes": "--max-request-mb",
    "max_images": "--max-images",
    "max_image_pixels": "--max-image-pixels",
    "trace_path": "--trace",
    "shutdown_timeout_s": "--shutdown-timeout",
}


def settings_from_args(args: argparse.Namespace, token: str | None):  # type: ignore[no-untyped-def]
    """``ServiceSettings`` from the parsed flags (a ``UsageError`` names a bad one)."""
    from lera_flow.option_assignments import validate_flags
    from lera_flow.service.settings import ServiceSettings

    router = RouterSettings.from_args(args)
    values: dict[str, object] = {
        "host": args.host,
        "port": args.port,
        "token": token,
        "default_pipeline": args.pipeline,
        "default_model": args.model,
        "allow_models": tuple(args.allow_models),
        "max_in_flight": args.max_in_flight,  # None: the router's max_concurrency (ServiceSettings)
        "request_timeout_s": args.request_timeout,
        "body_timeout_s": args.body_timeout,
        "max_request_bytes": _megabytes(args.max_request_mb),
        "max_images": args.max_images,
        "shutdown_timeout_s": args.shutdown_timeout,
        "search_path": tuple(args.search_path),
        "overrides": tuple(args.overrides),
        "router": router,
    }
    if args.trace is not None:  # else the settings' default: a file in the state directory
        values["trace_path"] = None if args.trace == "none" else args.trace
    if args.max_image_pixels is not None:
        values["max_image_pixels"] = args.max_image_pixels
    return validate_flags(values, ServiceSettings, FLAGS)


def _megabytes(value: float) -> int:
    if not 0.001 <= value <= 4096:  # NaN fails too
        raise UsageError(f"--max-request-mb {value}: give a size between 0.001 and 4096 MB")
    return int(value * 1024 * 1024)


def main(args: argparse.Namespace) -> int:
    from lera_flow.http_common.auth import check_exposure, load_token
    from lera_flow.service import require_serve_extra

    require_serve_extra()
    token = load_token(args.token_file)
    check_exposure(args.host, token, "serve")
    settings = settings_from_args(args, token)
    workers = getattr(args, "workers", 1)
    if not 1 <= workers <= 64:
        raise UsageError(f"--workers {workers}: give a number of server processes between 1 and 64")
    details = (lambda url: f"API docs at {url}/docs; traces: {settings.trace_path or 'off'}; "
                           f"cache: {settings.router.cache_mode}")
    if workers > 1:
        from lera_flow.service.workers import serve_workers

        return serve_workers(settings, workers=workers, token_required=token is not None, details=details)

    from lera_flow.http_common.shutdown import serve_app
    from lera_flow.service.app import create_app

    app = create_app(settings)

    return serve_app(
        app, command="serve", host=settings.host, port=settings.port, gate=app.state.gate,
        shutdown_timeout_s=settings.shutdown_timeout_s, token_required=token is not None, details=details,
    )
