"""The ``lera-flow`` command: argument parsing and dispatch, nothing else.

Every subcommand's work lives in ``lera_flow.commands.<name>.main(args)``,
imported only when that subcommand runs, so ``--help`` stays fast and never
imports litellm or pybullet. Every flag has help text with its default, and
every command an example. A ``LeraFlowError`` becomes one readable line on
stderr and its exit code (2 for user/config errors); anything else is a bug
and keeps its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Sequence

from lera_flow import defaults
from lera_flow.errors import LeraFlowError
from lera_flow.redaction import redact

CACHE_MODES = ("live", "record", "replay", "off")


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Examples (the epilog) kept as written; each flag's default appended to its help.

    A flag whose default belongs to a pydantic model (``model_default``) is parsed
    with default None, so the model applies its own default; the help looks the
    value up only when it is printed (``--help`` stays fast)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = model_default(action) if hasattr(action, "model_default") else action.default
        if "%(default)" in text or default in (None, False, [], argparse.SUPPRESS) or not action.option_strings:
            return text
        shown = " ".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        return f"{text} (default: {shown})"


def from_model(action: argparse.Action, target: str, field: str) -> argparse.Action:
    """Mark ``action``'s default as ``field`` of the model at ``target`` (``module:Class``)."""
    action.model_default = (target, field)  # type: ignore[attr-defined]
    return action


def model_default(action: argparse.Action) -> object:
    target, field = action.model_default  # type: ignore[attr-defined]
    module_name, _, class_name = target.partition(":")
    info = getattr(importlib.import_module(module_name), class_name).model_fields[field]
    return info.get_default(call_default_factory=True)


ROUTER = "lera_flow.router.settings:RouterSettings"
RUN = "lera_flow.evaluation.run_spec:RunSpec"


def _examples(*lines: str) -> str:
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--search-path",
        action="append",
        default=[],
        metavar="DIR",
        help="extra directory with pipelines/, stages/, action_schemas/ "
        "(repeatable; also LERA_FLOW_PATH, ':'-separated)",
    )


def _add_json(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--json", action="store_true", help=f"print {what} as JSON instead of text")


def _add_env_options(p: argparse.ArgumentParser, *, with_env: bool = True) -> None:
    if with_env:
        p.add_argument("--env", default="tabletop", help="environment name (`lera-flow envs` lists them)")
    p.add_argument(
        "--env-opt",
        dest="env_options",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an environment option, e.g. drop_probability=1 (repeatable; `lera-flow envs` lists them)",
    )


def _add_overrides(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a pipeline field, e.g. stages.look.model=openai/gpt-4o (repeatable)",
    )


def _add_model_options(p: argparse.ArgumentParser) -> None:
    from_model(p.add_argument(
        "--cache-mode", choices=CACHE_MODES,
        help="response cache: record (answer from the cache; call and store on a miss), replay (cache "
        "only; a miss is an error), live (always call; store the fresh answers), off (no cache); "
        "set LERA_FLOW_CACHE to change the default",
    ), ROUTER, "cache_mode")
    from_model(p.add_argument("--cache-dir", help="folder of the response cache (also LERA_FLOW_CACHE_DIR)"),
               ROUTER, "cache_dir")
    p.add_argument("--api-base", default=None, help="base URL of the provider's server, with or without its "
                   "version path: http://host:8000/v1 (OpenAI-style), http://host:11434 (Ollama), "
                   "https://NAME.openai.azure.com (Azure); `lera-flow providers` lists every form "
                   "(default: the provider's own)")
    p.add_argument("--api-key-env", default=None, metavar="VAR",
                   help="variable holding the key for --api-base; a provider's own key (OPENAI_API_KEY, ...) "
                   "is sent only to that provider's host (default: no key to other hosts)")
    p.add_argument("--api-version", default=None,
                   help="Azure OpenAI API version, e.g. 2024-06-01 (default: $AZURE_API_VERSION)")
    from_model(p.add_argument("--timeout", type=float, help="seconds one model call attempt may take in all "
                              "(an answer that drips is cut off too)"), ROUTER, "timeout_s")
    from_model(p.add_argument("--retries", type=int, help="retries per model call (429, 5xx, timeouts)"),
               ROUTER, "retries")
    from_model(p.add_argument("--max-concurrency", type=int, help="model calls in flight over the whole run"),
               ROUTER, "max_concurrency")
    p.add_argument("--vision", action="append", default=[], metavar="MODEL=true|false",
                   help="whether MODEL sees images, over litellm's list (repeatable; also vision: in a "
                   "pipeline file); a stage sending images to a model not known to see them is named "
                   "before the first call")
    p.add_argument("--budget", type=float, default=None,
                   help="stop new calls once this cost in USD is spent; refused when a model's price is "
                   "unknown, unless --price or --max-calls bounds the run (default: no budget)")
    p.add_argument("--price", action="append", default=[], metavar="MODEL=IN,OUT",
                   help="USD per million input and output tokens of MODEL, e.g. azure/my-gpt4o=2.5,10, "
                   "for models litellm has no price for (repeatable)")
    p.add_argument("--max-calls", type=int, default=None,
                   help="stop new calls after this many provider calls (default: no limit)")
    _add_overrides(p)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lera-flow",
        description="Replanning with visual feedback: LERa pipelines as YAML graphs of prompt stages.",
        formatter_class=HelpFormatter,
        epilog=_examples(
            "lera-flow run --env tabletop --pipeline none lera --model reference --jobs 2",
            "lera-flow <command> --help   (every command has examples)",
        ),
    )
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    def command(name: str, summary: str, *examples: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=summary, description=summary, formatter_class=HelpFormatter,
                              epilog=_examples(*examples))

    p = command("validate", "check pipeline, stage spec, template and action-schema files",
                "lera-flow validate pipelines/lera.yaml", "lera-flow validate my_project/",
                "lera-flow validate stages/look.j2")
    p.add_argument("files", nargs="+", metavar="PATH",
                   help="files to check; a folder checks every YAML and .j2 file below it")
    _add_common(p)

    p = command("schema", "print the JSON Schema of a file kind, for editor completion",
                "lera-flow schema pipeline > pipeline.schema.json")
    p.add_argument("kind", nargs="?", default="pipeline", choices=("pipeline", "stage", "action-schema"),
                   help="which file kind (default: pipeline)")
    _add_common(p)

    p = command("pipelines", "list the pipelines found (shipped ones and the search path)",
                "lera-flow pipelines", "lera-flow pipelines --search-path my_project --json")
    _add_json(p, "the list")
    _add_common(p)

    p = command("show", "print a pipeline's stages, wiring and models",
                "lera-flow show lera", "lera-flow show lera --model openai/gpt-4o --set stages.look.model=openai/gpt-4o-mini")
    p.add_argument("pipeline", help="pipeline name or file")
    p.add_argument("--model", default=defaults.DEFAULT_MODEL, help="the run's default model")
    _add_overrides(p)
    _add_json(p, "the resolved pipeline")
    _add_common(p)

    p = command("render", "show the exact messages a stage would send (no model is called)",
                "lera-flow render lera --stage look --example",
                "lera-flow render lera --stage replan --example --env virtualhome")
    p.add_argument("pipeline", help="pipeline name or file")
    p.add_argument("--stage", required=True, help="stage id in the pipeline")
    p.add_argument("--example", action="store_true", help="fill the inputs with a built-in example")
    p.add_argument("--env", default="tabletop", help="environment whose example is used")
    _add_overrides(p)
    _add_common(p)

    p = command("replan", "one replan for a real robot: instruction, image and plan in, new plan out",
                "lera-flow replan --instruction 'put the cyan block in the red bowl' --image frame.png \\",
                "    --plan \"locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()\" \\",
                "    --failed-action 4 --model openai/gpt-4o")
    p.add_argument("--pipeline", default=defaults.DEFAULT_PIPELINE, help="pipeline name or file")
    p.add_argument("--model", default=defaults.DEFAULT_MODEL, help="litellm model string, or reference")
    p.add_argument("--instruction", required=True, help="the task the robot was given")
    p.add_argument("--image", help="camera image file (PNG or JPEG), for pipelines that look")
    p.add_argument("--plan", required=True, help="the current plan, e.g. \"locate('a'), pick('a')\"")
    p.add_argument("--executed", default="",
                   help=f"actions already executed (default: those before {defaults.FAILED_ACTION_FLAG})")
    p.add_argument(defaults.FAILED_ACTION_FLAG, "--failed", dest=defaults.FAILED_ACTION, type=int, default=1,
                   help=f"1-based index of the failed action in --plan (the service's {defaults.FAILED_ACTION})")
    p.add_argument("--objects", default=None,
                   help="comma-separated object vocabulary (default: the names quoted in --plan)")
    p.add_argument("--action-schema", default=None, help="action schema of the plan (default: the pipeline's)")
    _add_json(p, "the whole result")
    p.add_argument(
        "--hints",
        default=None,
        metavar="FILE",
        help="privileged state, required by --model reference (YAML/JSON: plan, facts, failure)",
    )
    _add_common(p)
    _add_model_options(p)

    p = command("run", "benchmark pipelines x models over an environment's scenarios",
                "lera-flow run --env tabletop --pipeline none lera --model reference --jobs 2",
                "lera-flow run --pipeline lera baseline --model openai/gpt-4o --budget 5 --out runs/gpt4o",
                "lera-flow run --env-opt drop_probability=1 --env-opt drop_places=1 --pipeline lera",
                "lera-flow run --out runs/gpt4o --resume ...   (continue a stopped run)")
    p.add_argument("--pipeline", nargs="+", default=[defaults.DEFAULT_PIPELINE],
                   help="pipeline names or files; 'none' is the Oracle")
    p.add_argument("--model", nargs="+", default=[defaults.DEFAULT_MODEL], help="litellm model strings, or reference")
    p.add_argument("--tasks", default="all", help="'all' or task ids, e.g. 1,3,5 or 2-4")
    p.add_argument("--runs", type=int, default=None,
                   help="runs per task (default: the environment's; 10 on the tabletop)")
    from_model(p.add_argument("--jobs", type=int, help="worker processes (each runs many episodes at once); "
                              "the default is one per core"), RUN, "jobs")
    from_model(p.add_argument("--executor", choices=("local", "ray"),
                              help="local worker processes, or Ray (pip install 'lera-flow[ray]')"), RUN, "executor")
    p.add_argument("--ray-address", default=None,
                   help="address of an existing Ray cluster (default: start a local instance)")
    p.add_argument("--out", default=None, help="run directory (default: runs/<timestamp>)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out, skipping finished episodes")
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
    from_model(p.add_argument(
        "--cache-scope", choices=("episode", "prompt"),
        help="episode: each call of each episode is its own sample; prompt: equal prompts share one "
        "answer (cheap iteration; runs are then not independent samples)"), ROUTER, "cache_scope")
    p.add_argument("--no-progress", action="store_true", help="no progress bar or progress lines")
    _add_json(p, "the summary")
    _add_env_options(p)
    _add_common(p)
    _add_model_options(p)

    p = command("compare", "put the Table-I rows of several runs side by side",
                "lera-flow compare runs/gpt4o runs/gemini", "lera-flow compare runs/a runs/b --json")
    p.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run directories (the first is the baseline)")
    p.add_argument("--force", action="store_true", help="compare runs of different environments anyway")
    _add_json(p, "the comparison")

    p = command("serve", "the replanning service for robots over HTTP (needs the [serve] extra)",
                "LERA_FLOW_TOKEN=... lera-flow serve --model openai/gpt-4o --port 8080",
                "lera-flow serve --model reference --cache-mode replay --cache-dir tests/cache   (offline robot tests)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (beyond loopback: a token is required)")
    p.add_argument("--port", type=int, default=8080, help="port to listen on (0: a free one, printed at start)")
    p.add_argument("--token-file", default=None, metavar="FILE",
                   help="file holding the bearer token (default: $LERA_FLOW_TOKEN)")
    p.add_argument("--pipeline", default=defaults.DEFAULT_PIPELINE, help="pipeline of a request that names none")
    p.add_argument("--model", default=defaults.DEFAULT_MODEL, help="model of a request that names none")
    p.add_argument("--allow-model", dest="allow_models", action="append", default=[], metavar="GLOB",
                   help="a model pattern a request may choose, e.g. 'openai/gpt-4o*' (repeatable; "
                   "default: only --model; '*' allows any)")
    p.add_argument("--max-in-flight", type=int, default=None,
                   help="replans in flight before answering 429 (default: --max-concurrency)")
    p.add_argument("--request-timeout", type=float, default=120.0, help="seconds per replan before 504")
    p.add_argument("--body-timeout", type=float, default=30.0,
                   help="seconds a request body may take to arrive before 408 (it is read before the request "
                        "takes a slot, so stalled uploads lock nobody out)")
    p.add_argument("--max-request-mb", type=float, default=8.0, help="largest request body before 413")
    p.add_argument("--max-images", type=int, default=8, help="images per request")
    p.add_argument("--max-image-pixels", type=int, default=None, help="width x height per image (default 4096x4096)")
    p.add_argument("--trace", default=None, metavar="FILE",
                   help="JSONL trace, one line per request ('-': stdout, 'none': off; "
                        "default: $XDG_STATE_HOME/lera-flow/serve.trace.jsonl, ~/.local/state/... when unset)")
    p.add_argument("--shutdown-timeout", type=float, default=30.0,
                   help="longest wait for calls in flight after SIGTERM")
    p.add_argument("--workers", type=int, default=1,
                   help="server processes on the one port, sharing --max-in-flight, --max-concurrency and "
                        "the budget (default 1)")
    _add_common(p)
    _add_model_options(p)

    p = command("serve-env", "serve a built-in environment over the remote-env HTTP protocol",
                "lera-flow serve-env tabletop --port 8090",
                "lera-flow run --env remote --env-opt url=http://127.0.0.1:8090 --pipeline lera   (in another shell)")
    p.add_argument("env", help="environment name (tabletop, virtualhome, or any registered one)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (beyond loopback: a token is required)")
    p.add_argument("--port", type=int, default=8090, help="port to listen on (0: a free one, printed at start)")
    p.add_argument("--token-file", default=None, metavar="FILE",
                   help="file holding the bearer token (default: $LERA_FLOW_TOKEN)")
    p.add_argument("--max-sessions", type=int, default=8, help="environment instances at once (one per client)")
    p.add_argument("--session-idle-timeout", type=float, default=600.0,
                   help="seconds after which an unused session may be dropped for a new one (clients "
                        "without heartbeats)")
    p.add_argument("--session-lease", type=float, default=30.0, metavar="SECONDS",
                   help="a session whose client sent no heartbeat for this long is reclaimed, with its "
                        "environment (a client killed with kill -9); clients renew every third of it (default 30)")
    p.add_argument("--shutdown-timeout", type=float, default=30.0,
                   help="longest wait for calls in flight after SIGTERM")
    _add_env_options(p, with_env=False)


    p = command("trace", "print one episode of a run: its steps, replans and stage outputs",
                "lera-flow trace runs/20261214-101500 --task 3 --run 0",
                "lera-flow trace runs/gpt4o --task 3 --run 0 --pipeline lera --json")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run directory")
    p.add_argument("--task", type=int, required=True, help="task id")
    p.add_argument("--run", type=int, default=0, help="run number")
    p.add_argument("--pipeline", default=None, help="which pipeline's episode (default: the only one, "
                   "or the first that is not the Oracle)")
    p.add_argument("--model", default=None, help="which model's episode (default: the run's first)")
    _add_json(p, "the episode record")

    p = command("tasks", "list an environment's tasks",
                "lera-flow tasks", "lera-flow tasks --env virtualhome", "lera-flow tasks --json | head")
    _add_env_options(p)
    _add_json(p, "the tasks")

    p = command("providers", "list the provider families: model strings, --api-base forms, keys, vision, cost",
                "lera-flow providers", "lera-flow providers --json")
    _add_json(p, "the table")

    p = command("envs", "list the environments, their options and the agent options",
                "lera-flow envs", "lera-flow envs --json")
    _add_json(p, "the listing")

    p = command("cache", "inspect the response cache or move it to and from cassettes",
                "lera-flow cache stats", "lera-flow cache export tests/cassettes/my-run.cassette.jsonl",
                "lera-flow cache import tests/cassettes/my-run.cassette.jsonl")
    cache_sub = p.add_subparsers(dest="cache_command", metavar="ACTION", required=True)
    for name, help_text in (
        ("stats", "entries, size, hits"),
        ("clear", "delete every entry"),
        ("export", "write entries to a JSONL cassette"),
        ("import", "read a JSONL cassette into the cache"),
    ):
        cp = cache_sub.add_parser(name, help=help_text, description=help_text, formatter_class=HelpFormatter)
        cp.add_argument("--cache-dir", default=defaults.cache_dir(),
                        help="folder of the response cache (also LERA_FLOW_CACHE_DIR)")
        if name in ("export", "import"):
            cp.add_argument("file", metavar="FILE", help="the cassette file (JSONL)")
        if name == "import":
            cp.add_argument("--overwrite", action="store_true",
                            help="replace recorded answers that the cassette answers differently")
    return parser


def unrecognized(extra: Sequence[str], argv: Sequence[str]) -> str:
    """The message for arguments no flag took, with a hint where a one-value flag was given a
    list (``--tasks 1 2`` means ``--tasks 1,2``)."""
    text = "unrecognized arguments: " + " ".join(extra)
    tokens = list(argv)
    for flag in ("--tasks", "--runs", "--jobs"):
        if flag in tokens:
            start = tokens.index(flag) + 1
            values = tokens[start:start + 1 + len(extra)]
            if len(values) > 1 and values[1:] == list(extra)[: len(values) - 1]:
                joined = ",".join(values) if flag == "--tasks" else values[0]
                text += f" ({flag} takes one value, e.g. {flag} {joined})"
    return text


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    tokens = list(sys.argv[1:] if argv is None else argv)
    args, extra = parser.parse_known_args(tokens)
    if extra:  # one line, as every other bad input (argparse would print the usage first)
        command = getattr(args, "command", None)
        print(f"lera-flow{' ' + command if command else ''}: error: {unrecognized(extra, tokens)}", file=sys.stderr)
        return 2
    if args.version:
        from lera_flow import __version__

        print(f"lera-flow {__version__}")
        return 0
    if not args.command:
        parser.print_help()
        return 2
    module = importlib.import_module(f"lera_flow.commands.{args.command.replace('-', '_')}")

    try:
        code = int(module.main(args) or 0)
        sys.stdout.flush()
        return code
    except BrokenPipeError:  # `lera-flow tasks | head`: the reader is gone; not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except LeraFlowError as exc:  # redact was imported up front: an error path needs no file
        print(f"lera-flow {args.command}: error: {redact(str(exc))}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"lera-flow {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
