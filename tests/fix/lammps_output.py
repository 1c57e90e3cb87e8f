"""Readers for the small outputs the fix's tests produce (dump frames, thermo rows, fix
ave/time vector blocks): the package's own readers, under the names the tests use."""

from __future__ import annotations

from mbs.io.avetime import read_vector_blocks as read_ave_time_vector
from mbs.io.dump import read_columns as read_dump
from mbs.io.thermo import thermo_rows as read_thermo

__all__ = ["read_ave_time_vector", "read_dump", "read_thermo"]
