"""Synthetic run directories with known answers (mbs.post.synthetic.make_run)."""

from __future__ import annotations

import pytest

from mbs.post.synthetic import make_run


@pytest.fixture
def run_factory(tmp_path):
    counter = iter(range(1000))

    def _make(**kw):
        return make_run(tmp_path / f"run{next(counter)}", **kw)
    return _make
