"""Response cache: recorded model answers keyed by request hash, with record/replay.

``ResponseCache`` is the store, ``request_key`` the key, ``CacheMode`` the
modes; cassettes move entries to and from JSONL files.
"""

from lera_flow.cache.cassettes import export_cassette, import_cassette, read_cassette
from lera_flow.cache.keys import messages_digest, request_key
from lera_flow.cache.modes import CACHE_MODES, CacheMode
from lera_flow.cache.response_store import CachedResponse, CacheStats, ResponseCache

__all__ = [
    "CACHE_MODES",
    "CacheMode",
    "CacheStats",
    "CachedResponse",
    "ResponseCache",
    "export_cassette",
    "import_cassette",
    "messages_digest",
    "read_cassette",
    "request_key",
]
