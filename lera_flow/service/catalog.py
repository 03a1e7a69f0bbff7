"""The pipelines a request may name: those on the server's search path, by name only.

A request never names a file: ``Catalog.check`` accepts only a name that
``GET /v1/pipelines`` lists and refuses anything else as a ``PipelineError``
with status 404 and a did-you-mean. ``Catalog.describe`` loads each pipeline
once (with the server's ``--set`` overrides) to list its stages; both are read once
per server (restart it to offer a new pipeline file). ``Catalog.pipeline`` loads a
pipeline for one model once and hands the same executable ``Pipeline`` to every
request that names that pair (the last ``MAX_LOADED`` pairs): no request pays
for YAML, templates or the schema.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any, Sequence

from lera_flow import resources
from lera_flow.errors import LeraFlowError, PipelineError
from lera_flow.lookup import not_found
from lera_flow.service.models import PipelineInfo


MAX_LOADED = 32
"""Pipeline x model pairs kept loaded; the least recently used one goes first."""


class Catalog:
    def __init__(self, *, search_path: Sequence[str], overrides: Sequence[str], default_model: str) -> None:
        self.search_path = tuple(search_path)
        self.overrides = tuple(overrides)
        self.default_model = default_model
        self._lock = threading.RLock()
        self._names: list[str] | None = None
        self._described: list[PipelineInfo] | None = None
        self._loaded: OrderedDict[tuple[str, str], Any] = OrderedDict()

    def names(self) -> list[str]:
        """The pipeline names on the search path, as found at the first request."""
        with self._lock:
            if self._names is None:
                self._names = resources.available("pipelines", self.search_path)
            return list(self._names)

    def check(self, name: str) -> None:
        names = self.names()
        if name in names:
            return
        error = not_found("pipeline", name, names, PipelineError, problem=f"no pipeline named {name!r} on this server")
        error.http_status = 404  # type: ignore[attr-defined]
        raise error

    def pipeline(self, name: str, model: str) -> Any:
        """The executable ``Pipeline`` ``name`` with ``model`` as its run model, loaded once."""
        from lera_flow.pipeline.loader import load_pipeline

        self.check(name)
        with self._lock:
            key = (name, model)
            if key in self._loaded:
                self._loaded.move_to_end(key)
            else:
                self._loaded[key] = load_pipeline(name, search_path=self.search_path, overrides=self.overrides,
                                                  default_model=model)
                while len(self._loaded) > MAX_LOADED:  # requests choosing model strings: a bounded cache
                    self._loaded.popitem(last=False)
            return self._loaded[key]

    def describe(self) -> list[PipelineInfo]:
        with self._lock:
            if self._described is None:
                self._described = [self._info(name) for name in self.names()]
            return list(self._described)

    def _info(self, name: str) -> PipelineInfo:
        from lera_flow.pipeline.loader import load_pipeline

        try:
            pipeline = load_pipeline(name, search_path=self.search_path, overrides=self.overrides,
                                     default_model=self.default_model)
        except LeraFlowError as exc:
            return PipelineInfo(name=name, error=str(exc))
        return PipelineInfo(
            name=name,
            description=pipeline.spec.description or "",
            stages=[stage.id for stage in pipeline.stages],
            uses_image=bool(pipeline.uses_image),
            action_schema=pipeline.spec.action_schema,
        )
