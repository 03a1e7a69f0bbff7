"""Every exception lera-flow raises on purpose, in one tree.

Catch ``LeraFlowError`` to catch them all. The tree::

    LeraFlowError
    ├── UserError                 the user must change something (a file, a flag)
    │   ├── ConfigError           a pipeline/stage/schema file is wrong; carries
    │   │   │                     ``location`` (file:line:column), ``expected``
    │   │   │                     and a did-you-mean ``suggestion``
    │   │   ├── PipelineError     pipeline YAML: keys, wiring, cycles, types
    │   │   ├── StageSpecError    stage spec YAML
    │   │   ├── ActionSchemaError action schema YAML
    │   │   ├── TaskFileError     a VirtualHome task file (YAML or JSON): graph,
    │   │   │                     plan or goals
    │   │   └── TemplateError     Jinja2 syntax error, missing variable, or an
    │   │                         attempt to escape the sandbox
    │   ├── UsageError            a bad command-line argument or API argument
    │   │   └── ImageError        an image that is not a complete PNG/JPEG, or too big
    │   ├── RunConfigMismatch     ``--resume`` against a run made with another config
    │   └── StorageError          a file or folder lera-flow must write cannot be
    │                             (read-only, full disk, a file where a folder is
    │                             expected, a name too long); says what to do
    ├── PlanError                 model output that is not a valid plan; carries
    │                             ``step`` (0-based index or None) and ``reason``
    ├── NoAnswer                  the model refused, the provider blocked the answer,
    │                             or it was empty; carries ``outcome`` (refusal,
    │                             blocked, empty), ``detail`` (the provider's reason),
    │                             ``stage`` and ``model``; never retried as transient
    ├── ProviderError             a model provider failed; carries ``provider``,
    │   │                         ``model`` and ``retryable`` (never an API key)
    │   ├── AuthenticationError   bad or missing credentials
    │   ├── RateLimitError        429 after the configured retries
    │   ├── QuotaExceeded         quota or billing limit (e.g. ``insufficient_quota``):
    │   │                         never retried
    │   ├── ProviderTimeout       no answer within the call timeout
    │   ├── ProviderUnavailable   connection refused/reset, 5xx after retries
    │   ├── BadResponseError      an answer that is not a usable completion
    │   └── BudgetExceeded        the run's cost/call budget is spent
    ├── CacheError                the response store failed
    │   └── CacheMiss             ``replay`` mode found no stored response;
    │                             carries ``stage``, ``key``, ``model`` and ``sample``
    ├── ServiceError              the replanning service (``lera-flow serve``) refused
    │   │                         or failed a request; carries ``status`` (HTTP) and
    │   │                         ``retry_after_s``
    │   ├── ServiceAuthError      401: a missing or wrong bearer token
    │   ├── RequestTooLarge       413: the body is over the service's size limit
    │   ├── ServiceBusy           429: every slot for calls in flight is taken
    │   ├── ServiceUnavailable    503: the service is shutting down or cannot be reached
    │   └── RequestTimeout        504: no answer within the service's request timeout
    └── SimulationError           an environment could not be built or stepped
        └── RemoteEnvError        a remote environment (``--env remote``) answered
                                  with an error, timed out or went away; carries ``url``

The CLI prints a ``LeraFlowError`` as one readable message and exits 2 (user
and config errors) or 1 (a run that had failures); anything else is a bug and
keeps its traceback. The replanning service puts the class name of the error
in its error bodies; ``error_from_name`` turns one back into the exception.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SourceLocation:
    """A position in a source file, 1-based like editors show it."""

    path: str
    line: int | None = None
    column: int | None = None

    def __str__(self) -> str:
        if self.line is None:
            return self.path
        if self.column is None:
            return f"{self.path}:{self.line}"
        return f"{self.path}:{self.line}:{self.column}"


def _rebuild(cls: type, args: tuple, state: dict) -> "LeraFlowError":
    """Unpickle an error without calling its (keyword-only) ``__init__``."""
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class LeraFlowError(Exception):
    """Root of every error lera-flow raises on purpose."""

    exit_code: int = 2

    def __reduce__(self) -> tuple:
        # Errors cross process boundaries (the evaluation pool): pickle them by
        # state, since most subclasses take keyword-only arguments.
        return (_rebuild, (type(self), self.args, self.__dict__))


class UserError(LeraFlowError):
    """The user must change an input: a file, a flag, an argument."""


class ConfigError(UserError):
    """A configuration file is wrong at a known place.

    The message reads ``file:line:col: problem (got X; expected Y). Did you mean Z?``.
    """

    def __init__(
        self,
        problem: str,
        *,
        location: SourceLocation | None = None,
        got: str | None = None,
        expected: str | None = None,
        suggestion: str | None = None,
    ) -> None:
        self.problem = problem
        self.location = location
        self.got = got
        self.expected = expected
        self.suggestion = suggestion
        self.problems: tuple[ConfigError, ...] = ()
        """Every problem of the file, in file order, when there are several (``validate`` prints
        them all); the message then shows the first and counts the others."""
        super().__init__(self._format())

    def _format(self) -> str:
        head = f"{self.location}: " if self.location else ""
        details = []
        if self.got is not None:
            details.append(f"got {self.got}")
        if self.expected is not None:
            details.append(f"expected {self.expected}")
        text = head + self.problem
        if details:
            text += f" ({'; '.join(details)})"
        if self.suggestion:
            text += f". Did you mean {self.suggestion!r}?"
        return text


class PipelineError(ConfigError):
    """A pipeline file is wrong: unknown key, dangling reference, cycle, type."""


class StageSpecError(ConfigError):
    """A stage spec file is wrong."""


class ActionSchemaError(ConfigError):
    """An action schema file is wrong."""


class TaskFileError(ConfigError):
    """A user's VirtualHome task file is wrong: its graph, plan or goals."""


class TemplateError(ConfigError):
    """A stage template failed to compile or render."""

    def __init__(
        self,
        problem: str,
        *,
        stage: str,
        template: str,
        variable: str | None = None,
        location: SourceLocation | None = None,
        suggestion: str | None = None,
    ) -> None:
        self.stage = stage
        self.template = template
        self.variable = variable
        super().__init__(
            f"stage {stage!r}, template {template}: {problem}",
            location=location,
            suggestion=suggestion,
        )


class UsageError(UserError):
    """A bad command-line or API argument."""


class ImageError(UsageError):
    """An image from outside is not a complete, decodable PNG or JPEG within the limits."""


class RunConfigMismatch(UserError):
    """``--resume`` was asked of a run directory made with a different config."""


class StorageError(UserError):
    """A file or folder lera-flow must read or write cannot be; the message names it
    and says what to do."""


class PlanError(LeraFlowError):
    """Model output that cannot be turned into a valid plan.

    ``step`` is the 0-based index of the offending action (None when the text
    as a whole is unusable, e.g. empty).
    """

    exit_code = 1

    def __init__(self, reason: str, *, step: int | None = None, text: str | None = None) -> None:
        self.reason = reason
        self.step = step
        self.text = text
        where = f"step {step + 1}: " if step is not None else ""
        super().__init__(f"invalid plan: {where}{reason}")


class NoAnswer(LeraFlowError):
    """A stage got no answer to work with: the model refused (``refusal``), the provider
    blocked the prompt or the answer (``blocked``), or the answer was empty (``empty``).

    Not a provider failure: the call worked, and the same prompt would most likely get
    the same answer, so it is not retried (a stage may re-ask, see ``reask_on``)."""

    exit_code = 1

    def __init__(self, outcome: str, *, detail: str = "", stage: str = "", model: str = "") -> None:
        self.outcome = outcome
        self.detail = detail
        self.stage = stage
        self.model = model
        what = {"refusal": "the model refused to answer", "blocked": "the provider blocked the answer",
                "empty": "the answer was empty"}.get(outcome, f"no answer ({outcome})")
        where = ", ".join(p for p in (f"stage {stage}" if stage else "", model) if p)
        super().__init__(what + (f" ({where})" if where else "") + (f": {detail}" if detail else ""))


class ProviderError(LeraFlowError):
    """A model provider failed. Never carries credentials: the message is passed
    through ``lera_flow.redaction.redact`` (with ``secrets``) when it is made."""

    exit_code = 1

    def __init__(
        self,
        message: str,
        *,
        provider: str,
        model: str,
        retryable: bool = False,
        secrets: tuple[str | None, ...] = (),
    ) -> None:
        from lera_flow.redaction import redact

        self.provider = provider
        self.model = model
        self.retryable = retryable
        hint = "a retry may help" if retryable else "a retry will not help"
        super().__init__(redact(f"{provider} ({model}): {message} [{hint}]", secrets))


class AuthenticationError(ProviderError):
    """Credentials are missing or rejected."""


class RateLimitError(ProviderError):
    """The provider kept answering 429 after the configured retries."""


class QuotaExceeded(ProviderError):
    """The account's quota or billing limit is reached: waiting will not help."""


class ProviderTimeout(ProviderError):
    """No answer within the per-call timeout."""


class ProviderUnavailable(ProviderError):
    """Connection refused or reset, or server errors after the retries."""


class BadResponseError(ProviderError):
    """The provider answered with something that is not a usable completion."""


class BudgetExceeded(ProviderError):
    """The run's budget is spent; no new calls are made."""


class CacheError(LeraFlowError):
    """The response store failed."""


class CacheMiss(CacheError):
    """``replay`` mode found no stored response for a request.

    ``sample`` (a ``SampleIdentity``, when the call belongs to an episode) names the task,
    run and the stage's call; the message says how to record what is missing."""

    def __init__(self, *, stage: str, key: str, model: str | None = None, sample: object = None) -> None:
        self.stage = stage
        self.key = key
        self.model = model
        self.sample = sample
        on = f" for model {model!r}" if model else ""
        if sample is None:
            where, advice = "", "record it with --cache-mode record, or run live"
        else:
            where = (f" at task {getattr(sample, 'task', '?')} run {getattr(sample, 'run', '?')} (call "
                     f"{getattr(sample, 'ordinal', 0) + 1} of this stage in the episode)")
            advice = ("the finished episodes are kept: run the same command with --cache-mode record "
                      "--resume to record the rest")
        super().__init__(f"replay cache miss in stage {stage!r}{on}{where}, key {key}; {advice}")


class SimulationError(LeraFlowError):
    """An environment could not be built, reset or stepped."""

    exit_code = 1


class ServiceError(LeraFlowError):
    """The replanning service refused or failed a request.

    ``status`` is the HTTP status; ``retry_after_s`` is how long the service
    asked the caller to wait before trying again (None: no advice).
    """

    exit_code = 1
    status: int = 500

    def __init__(self, message: str, *, status: int | None = None, retry_after_s: float | None = None) -> None:
        if status is not None:
            self.status = status
        self.retry_after_s = retry_after_s
        super().__init__(message)


class ServiceAuthError(ServiceError):
    """401: the request has no bearer token, or the wrong one."""

    status = 401


class RequestTooLarge(ServiceError):
    """413: the request body is over the service's size limit."""

    status = 413


class ServiceBusy(ServiceError):
    """429: the service is at its limit of calls in flight; retry after ``retry_after_s``."""

    status = 429


class ServiceUnavailable(ServiceError):
    """503: the service is shutting down (or the client cannot reach it)."""

    status = 503


class RequestTimeout(ServiceError):
    """504: the replan did not finish within the service's request timeout."""

    status = 504


class RemoteEnvError(SimulationError):
    """A remote environment answered with an error, timed out or went away.

    ``url`` is the environment server's address (never a token).
    """

    def __init__(self, message: str, *, url: str) -> None:
        self.url = url
        super().__init__(f"remote environment {url}: {message}")


def error_from_name(name: str, message: str, attributes: dict | None = None) -> LeraFlowError:
    """The ``LeraFlowError`` subclass called ``name`` (``ServiceError`` for a name this
    tree does not know), carrying ``message`` and ``attributes``, without calling its
    ``__init__`` (most subclasses take keyword-only arguments)."""
    cls = globals().get(name)
    if not (isinstance(cls, type) and issubclass(cls, LeraFlowError)):
        cls = ServiceError
    return _rebuild(cls, (message,), dict(attributes or {}))
