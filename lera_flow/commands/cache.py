"""``lera-flow cache stats|clear|export FILE|import FILE`` on the response cache.

``stats`` prints entries, size and hit/miss counters; ``clear`` deletes every
entry; ``export``/``import`` move entries to and from a JSONL cassette (an
import checks every entry first and refuses to replace a different recorded
answer unless ``--overwrite``).
"""

from __future__ import annotations

import argparse

from lera_flow.cache.cassettes import export_cassette, import_cassette
from lera_flow.cache.response_store import ResponseCache
from lera_flow.units import human_bytes


def main(args: argparse.Namespace) -> int:
    with ResponseCache(args.cache_dir, "record") as cache:
        action = args.cache_command
        if action == "stats":
            stats = cache.stats()
            lookups = stats.hits + stats.misses
            rate = f" ({100.0 * stats.hits / lookups:.1f}% hits)" if lookups else ""
            print(f"directory: {stats.directory}")
            print(f"entries:   {stats.entries}")
            print(f"size:      {human_bytes(stats.size_bytes)}")
            print(f"hits:      {stats.hits}")
            print(f"misses:    {stats.misses}{rate}")
        elif action == "clear":
            print(f"deleted {cache.clear()} entries from {cache.directory}")
        elif action == "export":
            print(f"exported {export_cassette(cache, args.file)} entries to {args.file}")
        elif action == "import":
            count = import_cassette(cache, args.file, overwrite=args.overwrite)
            print(f"imported {count} new entries into {cache.directory}")
    return 0
