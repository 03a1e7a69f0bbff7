"""The run's progress bar: done/total, SR so far, cost so far, ETA (tqdm).

A tqdm bar on stderr when it is a terminal; otherwise (CI logs) one line at
each quarter of the run instead of carriage-return noise; nothing at all
with ``--no-progress``.
"""

from __future__ import annotations

import sys
from typing import Mapping, TextIO

from lera_flow.agent.records import EpisodeRecord
from lera_flow.evaluation.summary import agent_label


class RunProgress:
    def __init__(self, total: int, done: int, *, enabled: bool, stream: TextIO | None = None,
                 names: Mapping[str, str] | None = None) -> None:
        self.stream = stream or sys.stderr
        self.names = dict(names or {})
        """Pipeline as given -> its name (``summary.pipeline_names``)."""
        self.total = total
        self.done = done
        self.successes = 0
        self.finished = 0
        self.per_agent: dict[str, list[int]] = {}
        """Agent label -> [successes, finished] of this session."""
        self.cost = 0.0
        self.cost_unknown = False
        self._bar = None
        self._notes = enabled
        self._next_note = 0.25
        if enabled and self.stream.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, unit="ep", file=self.stream,
                             dynamic_ncols=True, smoothing=0.1)

    def update(self, record: EpisodeRecord) -> None:
        self.done += 1
        self.finished += 1
        self.successes += record.success
        tally = self.per_agent.setdefault(agent_label(record.pipeline, self.names), [0, 0])
        tally[0] += record.success
        tally[1] += 1
        for rep in record.replans:
            for stage in rep.result.stages:
                if stage.cost_usd is None:
                    self.cost_unknown = self.cost_unknown or not stage.cache_hit
                else:
                    self.cost += stage.cost_usd
        rates = ", ".join(f"{name} {100.0 * won / seen:.0f}%" for name, (won, seen) in self.per_agent.items())
        postfix = f"SR {rates}; cost {self.cost_text()}"
        if self._bar is not None:
            self._bar.set_postfix_str(postfix, refresh=False)
            self._bar.update(1)
        elif self._notes and self.total and self.done / self.total >= self._next_note:
            print(f"lera-flow run: {self.done}/{self.total} episodes, {postfix}", file=self.stream)
            while self._next_note <= self.done / self.total:
                self._next_note += 0.25

    def cost_text(self) -> str:
        text = f"${self.cost:.4f}"
        return text + " + unknown" if self.cost_unknown else text

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
