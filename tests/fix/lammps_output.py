"""Readers for the small outputs the fix's tests produce: the package's own (mbs.io)."""

from __future__ import annotations

from mbs.io.dump import read_columns as read_dump
from mbs.io.thermo import thermo_rows as read_thermo

__all__ = ["read_dump", "read_thermo"]
