"""Packed beds for the benchmarks, packed once and cached outside the clone:
$MBS_CACHE/bench/<bed name>-<config hash>/ (MBS_CACHE defaults to ~/.cache/mbs, as for LIGGGHTS).

The key is a hash of the whole config that packs the bed and of the mbs version, so a changed
grading, box, contact constant or seed (or a new release) packs anew; ensure_pack (the workflow's own) then reuses a finished pack there.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import mbs
from mbs.workflow.sweep import directory_lock, ensure_pack


def cache_root() -> Path:
    return Path(os.environ.get("MBS_CACHE") or Path.home() / ".cache" / "mbs").expanduser() / "bench"


def config_hash(config: dict) -> str:
    text = json.dumps({"config": config, "mbs": mbs.__version__}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def cached_pack(config: dict, config_file: str = "", say=print) -> Path:
    """Directory of the packed bed of `config` (bed.data), packing it first if not cached."""
    pack_dir = cache_root() / f"{config['bed']['name']}-{config_hash(config)}"
    with directory_lock(pack_dir):
        ensure_pack(config, pack_dir, config_file, say=say)
    return pack_dir
