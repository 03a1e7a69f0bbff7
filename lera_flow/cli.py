"""The ``lera-flow`` command: argument parsing and dispatch, nothing else.

Every subcommand's work lives in ``lera_flow.commands.<name>.main(args)``,
imported only when that subcommand runs, so ``--help`` stays fast and never
imports litellm or pybullet. A ``LeraFlowError`` becomes one readable line on
stderr and its exit code (2 for user/config errors); anything else is a bug
and keeps its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Sequence

CACHE_MODES = ("live", "record", "replay", "off")


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--search-path",
        action="append",
        default=[],
        metavar="DIR",
        help="extra directory with pipelines/, stages/, action_schemas/ "
        "(repeatable; also LERA_FLOW_PATH, ':'-separated)",
    )


def _add_env_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--env-opt",
        dest="env_options",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an environment option, e.g. drop_probability=1 (repeatable; `lera-flow envs` lists them)",
    )


def _add_model_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--cache-mode",
        choices=CACHE_MODES,
        default=os.environ.get("LERA_FLOW_CACHE", "record"),
        help="response cache mode (default: $LERA_FLOW_CACHE or 'record')",
    )
    p.add_argument("--cache-dir", default=os.environ.get("LERA_FLOW_CACHE_DIR", ".lera_cache"))
    p.add_argument("--api-base", default=None, help="base URL of an OpenAI-compatible server")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds per model call")
    p.add_argument("--retries", type=int, default=3, help="retries per model call")
    p.add_argument("--max-concurrency", type=int, default=4, help="parallel calls per provider")
    p.add_argument("--budget", type=float, default=None, help="stop new calls past this cost (USD)")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a pipeline field, e.g. stages.look.model=openai/gpt-4o",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lera-flow",
        description="Replanning with visual feedback: LERa pipelines as YAML graphs of prompt stages.",
    )
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("validate", help="check pipeline, stage and action-schema files")
    p.add_argument("files", nargs="+", metavar="FILE")
    _add_common(p)

    p = sub.add_parser("schema", help="print JSON Schema for editors")
    p.add_argument("kind", nargs="?", default="pipeline", choices=("pipeline", "stage", "action-schema"))
    _add_common(p)

    p = sub.add_parser("show", help="print a pipeline's stages, wiring and models")
    p.add_argument("pipeline", help="pipeline name or file")
    p.add_argument("--model", default="reference", help="the run's default model")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    _add_common(p)

    p = sub.add_parser("render", help="show the exact messages a stage would send (no call)")
    p.add_argument("pipeline", help="pipeline name or file")
    p.add_argument("--stage", required=True, help="stage id in the pipeline")
    p.add_argument("--example", action="store_true", help="fill inputs with a built-in example")
    p.add_argument("--env", default="tabletop", help="environment whose example is used")
    _add_common(p)

    p = sub.add_parser("replan", help="one-off replan: instruction, image, plan -> new plan")
    p.add_argument("--pipeline", default="lera")
    p.add_argument("--model", default="reference")
    p.add_argument("--instruction", required=True)
    p.add_argument("--image", help="camera image file (PNG or JPEG)")
    p.add_argument("--plan", required=True, help="the current plan, e.g. \"locate('a'), pick('a')\"")
    p.add_argument("--executed", default="", help="actions already executed")
    p.add_argument("--failed", type=int, default=1, help="1-based index of the failed action in --plan")
    p.add_argument("--objects", default=None, help="comma-separated object vocabulary")
    p.add_argument("--action-schema", default=None)
    p.add_argument("--json", action="store_true", help="print the whole result as JSON")
    p.add_argument(
        "--hints",
        default=None,
        metavar="FILE",
        help="privileged state for --model reference (YAML/JSON: plan, facts, failure)",
    )
    _add_common(p)
    _add_model_options(p)

    p = sub.add_parser("run", help="benchmark pipelines x models over an environment's scenarios")
    p.add_argument("--env", default="tabletop")
    p.add_argument("--pipeline", nargs="+", default=["lera"], help="pipeline names; 'none' = oracle")
    p.add_argument("--model", nargs="+", default=["reference"])
    p.add_argument("--tasks", default="all", help="'all' or a comma-separated list of task ids")
    p.add_argument("--runs", type=int, default=None, help="runs per task (default: the environment's, 10 on the tabletop)")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--out", default=None, help="run directory (default: runs/<timestamp>)")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--checker-flip-p", type=float, default=None,
                   help="shorthand for --agent-opt checker_flip_p=P (default 0)")
    p.add_argument("--save-frames", action="store_true", default=None,
                   help="shorthand for --agent-opt save_frames=true")
    p.add_argument("--max-replans", type=int, default=None,
                   help="shorthand for --agent-opt max_replans=N (default 5)")
    p.add_argument(
        "--agent-opt",
        dest="agent_options",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an agent option, e.g. oracle_policy=skip (repeatable; `lera-flow envs` lists them)",
    )
    p.add_argument("--no-progress", action="store_true")
    _add_env_options(p)
    _add_common(p)
    _add_model_options(p)

    p = sub.add_parser("serve", help="the replanning service for robots over HTTP (needs the [serve] extra)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (beyond loopback: a token is required)")
    p.add_argument("--port", type=int, default=8080, help="port to listen on (0: a free one, printed at start)")
    p.add_argument("--token-file", default=None, metavar="FILE",
                   help="file holding the bearer token (default: $LERA_FLOW_TOKEN)")
    p.add_argument("--pipeline", default="lera", help="pipeline of a request that names none")
    p.add_argument("--model", default="reference", help="model of a request that names none")
    p.add_argument("--allow-model", dest="allow_models", action="append", default=[], metavar="GLOB",
                   help="a model pattern a request may choose, e.g. 'openai/gpt-4o*' (repeatable; default: any)")
    p.add_argument("--max-in-flight", type=int, default=None,
                   help="replans in flight before answering 429 (default: --max-concurrency)")
    p.add_argument("--request-timeout", type=float, default=120.0, help="seconds per replan before 504")
    p.add_argument("--max-request-mb", type=float, default=8.0, help="largest request body before 413")
    p.add_argument("--max-images", type=int, default=8, help="images per request")
    p.add_argument("--max-image-pixels", type=int, default=None, help="width x height per image (default 4096x4096)")
    p.add_argument("--trace", default="lera-flow-serve.trace.jsonl", metavar="FILE",
                   help="JSONL trace, one line per request ('-': stdout, 'none': off)")
    p.add_argument("--shutdown-timeout", type=float, default=30.0,
                   help="longest wait for calls in flight after SIGTERM")
    _add_common(p)
    _add_model_options(p)

    p = sub.add_parser("serve-env", help="serve a built-in environment over the remote-env HTTP protocol")
    p.add_argument("env", help="environment name (tabletop, virtualhome, or any registered one)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (beyond loopback: a token is required)")
    p.add_argument("--port", type=int, default=8090, help="port to listen on (0: a free one, printed at start)")
    p.add_argument("--token-file", default=None, metavar="FILE",
                   help="file holding the bearer token (default: $LERA_FLOW_TOKEN)")
    p.add_argument("--max-sessions", type=int, default=8, help="environment instances at once (one per client)")
    p.add_argument("--session-idle-timeout", type=float, default=600.0,
                   help="seconds after which an unused session may be dropped for a new one")
    p.add_argument("--shutdown-timeout", type=float, default=30.0,
                   help="longest wait for calls in flight after SIGTERM")
    _add_env_options(p)

    p = sub.add_parser("compare", help="side-by-side summary of run directories")
    p.add_argument("runs", nargs="+", metavar="RUN_DIR")

    p = sub.add_parser("tasks", help="list an environment's tasks")
    p.add_argument("--env", default="tabletop")
    _add_env_options(p)

    p = sub.add_parser("envs", help="list the environments, their options and the agent options")
    p.add_argument("--json", action="store_true", help="print the listing as JSON")

    p = sub.add_parser("cache", help="inspect or move the response cache")
    cache_sub = p.add_subparsers(dest="cache_command", metavar="ACTION", required=True)
    for name, help_text in (
        ("stats", "entries, size, hits"),
        ("clear", "delete every entry"),
        ("export", "write entries to a JSONL cassette"),
        ("import", "read a JSONL cassette into the cache"),
    ):
        cp = cache_sub.add_parser(name, help=help_text)
        cp.add_argument("--cache-dir", default=os.environ.get("LERA_FLOW_CACHE_DIR", ".lera_cache"))
        if name in ("export", "import"):
            cp.add_argument("file", metavar="FILE")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.version:
        from lera_flow import __version__

        print(f"lera-flow {__version__}")
        return 0
    if not args.command:
        parser.print_help()
        return 2
    module = importlib.import_module(f"lera_flow.commands.{args.command.replace('-', '_')}")
    from lera_flow.errors import LeraFlowError

    try:
        return int(module.main(args) or 0)
    except LeraFlowError as exc:
        from lera_flow.redaction import redact

        print(f"lera-flow {args.command}: error: {redact(str(exc))}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"lera-flow {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
