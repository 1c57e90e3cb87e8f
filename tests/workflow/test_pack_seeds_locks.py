"""`mbs pack --seeds` writes seed_N/ and seeds.md into its -o, so it locks -o itself: while a
sweep holds T and T/pack, `mbs pack --seeds 1 -o T` (or -o T/pack) stops at once, "in use",
and writes nothing there."""

import fcntl

import pytest

from mbs_cli import QUICK, run_mbs


@pytest.mark.parametrize("target", ["T", "T/pack"])
def test_pack_seeds_into_a_locked_directory_is_refused(tmp_path, target):
    held = []
    for folder in (tmp_path / "T", tmp_path / "T" / "pack"):      # as a running sweep holds them
        folder.mkdir()
        handle = open(folder / ".mbs.lock", "a")
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.append(handle)
    try:
        proc = run_mbs("pack", QUICK, "--seeds", "1", "-o", tmp_path / target, check=False)
    finally:
        for handle in held:
            handle.close()
    assert proc.returncode == 2 and "is in use by another mbs command" in proc.stderr, proc.stderr
    assert sorted(p.name for p in (tmp_path / "T").rglob("*")) == [".mbs.lock", ".mbs.lock",
                                                                    "pack"]
