"""``RemoteOptions``: where the remote environment is and how long a call may take.

Recorded in ``run.json`` and every episode record, so it holds no secret: the
bearer token is read from the environment variable ``token_env`` names, and a
URL with credentials in it is refused.
"""

from __future__ import annotations

from urllib.parse import urlsplit

from pydantic import Field, field_validator

from lera_flow.envs.base import EnvOptions

DEFAULT_URL = "http://127.0.0.1:8090"


class RemoteOptions(EnvOptions):
    """An environment server (``lera-flow serve-env`` or your own) and the client's time limits."""

    url: str = Field(DEFAULT_URL, description="address of the environment server (lera-flow serve-env)")
    timeout_s: float = Field(
        60.0, gt=0.0, le=3600.0, description="seconds a call may take before the episode ends with env_error"
    )
    connect_timeout_s: float = Field(5.0, gt=0.0, le=600.0, description="seconds to establish a connection")
    connect_retries: int = Field(
        1, ge=0, le=10, description="retries of a refused connection (only a call that never reached the server)"
    )
    token_env: str = Field(
        "LERA_FLOW_TOKEN", description="environment variable holding the server's bearer token (if it needs one)"
    )

    @field_validator("url")
    @classmethod
    def _http_url_without_credentials(cls, value: str) -> str:
        parts = urlsplit(value)
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise ValueError("expected an http:// or https:// address with a host, e.g. http://127.0.0.1:8090")
        if parts.username or parts.password:
            raise ValueError("credentials do not belong in the URL (it is recorded); put the token in $LERA_FLOW_TOKEN")
        return value.rstrip("/")
