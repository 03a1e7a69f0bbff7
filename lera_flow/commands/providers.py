"""``lera-flow providers``: the provider table (model string, ``--api-base`` forms, key, vision, cost).

Reads only ``router.families`` (litellm is not imported).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from lera_flow.router.families import FAMILIES


def listing() -> list[dict[str, Any]]:
    """One row per provider family, as plain data."""
    return [{
        "family": f.name,
        "model": f.example,
        "prefixes": list(f.prefixes),
        "api_base_forms": list(f.forms),
        "url_built": f.url_for(f.forms[0].replace("HOST", "http://HOST"), f"{f.prefixes[0]}/MODEL")
        .removeprefix("http://"),
        "key_variable": f.key_env,
        "key_hosts": list(f.hosts),
        "vision": f.vision,
        "cost": f.cost,
    } for f in FAMILIES]


def main(args: argparse.Namespace) -> int:
    rows = listing()
    if args.json:
        print(json.dumps({"providers": rows}, indent=2))
        return 0
    for row in rows:
        print(f"{row['family']}: {row['model']}")
        print(f"  --api-base  {' | '.join(row['api_base_forms'])}")
        print(f"  calls       POST {row['url_built']}")
        key = row["key_variable"] or "none (--api-key-env VAR for a server that wants one)"
        hosts = f", sent only to {', '.join(row['key_hosts'])}" if row["key_hosts"] else ""
        print(f"  key         {key}{hosts}")
        print(f"  vision      {row['vision']}")
        print(f"  cost        {row['cost']}")
    print("\nAny other --api-base gets no provider key: name one with --api-key-env VAR.")
    return 0
