"""mbs.io.files, the one way the workflow's folders are read and written, on real files: a file
written whole or not at all (a rename: a link at its name is replaced, never followed; on an
error the old file stays and no temporary file is left), a lock or a log never opened through a
link or on a FIFO, a record read only from a regular file with its nesting limited, a name a
record gives a plain name inside its folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from mbs.errors import Refused
from mbs.io import files
from mbs.io.files import LinkRefused, RecordError


@pytest.fixture
def target(tmp_path) -> Path:
    """A file outside the folder, where a hostile link points."""
    path = tmp_path / "outside"
    path.write_text("not yours\n")
    return path


@pytest.fixture
def folder(tmp_path) -> Path:
    path = tmp_path / "folder"
    path.mkdir()
    return path


def test_an_atomic_write_replaces_a_link_and_leaves_its_target(folder, target):
    (folder / "run.json").symlink_to(target)
    files.write_atomic(folder / "run.json", "{}\n")
    assert not (folder / "run.json").is_symlink() and (folder / "run.json").read_text() == "{}\n"
    assert target.read_text() == "not yours\n"
    assert sorted(os.listdir(folder)) == ["run.json"]


def test_a_failed_write_keeps_the_old_file(folder):
    path = folder / "transport.csv"
    path.write_text("old table\n")
    with pytest.raises(RuntimeError):
        with files.replaced(path) as tmp:
            tmp.write_text("half a tab")
            raise RuntimeError("the disk filled")
    assert path.read_text() == "old table\n" and sorted(os.listdir(folder)) == [path.name]


def test_the_temporary_file_keeps_the_suffix(folder):
    with files.replaced(folder / "movie.gif") as tmp:
        assert tmp.suffix == ".gif" and tmp.parent == folder and tmp.name.startswith(".")
        tmp.write_bytes(b"GIF89a")
    assert (folder / "movie.gif").read_bytes() == b"GIF89a"


@pytest.mark.parametrize("opener", [files.open_lock, files.open_append])
def test_a_lock_or_a_log_is_never_opened_through_a_link(folder, tmp_path, opener):
    created = tmp_path / "created"
    (folder / ".mbs.lock").symlink_to(created)
    with pytest.raises(LinkRefused, match=r"\.mbs\.lock: a symbolic link"):
        opener(folder / ".mbs.lock")
    assert not created.exists()


def test_a_fifo_lock_is_refused_without_waiting(folder):
    os.mkfifo(folder / ".mbs.lock")
    with pytest.raises(Refused, match="not a regular file"):
        files.open_lock(folder / ".mbs.lock")


@pytest.mark.parametrize("kind", ["link", "fifo", "folder"])
def test_a_record_is_read_from_a_regular_file_only(folder, target, kind):
    path = folder / "run.json"
    if kind == "link":
        path.symlink_to(target)
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        path.mkdir()
    with pytest.raises(RecordError, match=f"^{path}: "):
        files.read_json(path)


def test_json_nesting(folder):
    assert files.nesting({"a": [1, {"b": [2]}]}) == 4 and files.nesting(3) == 0
    path = folder / "deep.json"
    path.write_text("[" * files.MAX_NESTING + "]" * files.MAX_NESTING)
    assert files.nesting(files.read_json(path)) == files.MAX_NESTING
    for depth in (files.MAX_NESTING + 1, 100_000):
        path.write_text("[" * depth + "]" * depth)
        with pytest.raises(RecordError, match="nested deeper than 32 levels"):
            files.read_json(path)
    path.write_text('{"a": ')
    with pytest.raises(RecordError, match=r"deep.json: not readable JSON \(JSONDecodeError"):
        files.read_json(path)


@pytest.mark.parametrize("name,plain", [("dump.lammpstrj", True), ("/etc/hostname", False),
                                        ("../run.json", False), ("..", False), (".", False),
                                        ("", False), ("a\0b", False), ("x" * 256, False),
                                        (5, False), (".mbs.lock", True)])
def test_a_plain_name(name, plain):
    assert files.is_plain_name(name) is plain


def test_a_name_longer_than_a_file_system_takes(tmp_path):
    files.check_path_length(tmp_path / ("x" * 255))
    with pytest.raises(Refused, match="has 256 bytes, more than the 255"):
        files.check_path_length(tmp_path / ("x" * 256) / "pack", "-o")


def test_links_in_a_folder_and_below_a_root(folder, target, tmp_path):
    files.refuse_links(folder)
    (folder / "sub").mkdir()
    (folder / "sub" / "file").write_text("own\n")
    assert files.no_link_below(folder / "sub" / "file", folder)
    (folder / "linked").symlink_to(folder / "sub", target_is_directory=True)
    assert not files.no_link_below(folder / "linked" / "file", folder)
    with pytest.raises(LinkRefused, match="linked: a symbolic link in a folder mbs writes"):
        files.refuse_links(folder)
    dest = tmp_path / "dest"
    files.copy_into(folder / "sub" / "file", dest / "a" / "b" / "file", dest)
    assert (dest / "a" / "b" / "file").read_text() == "own\n"
    (dest / "c").symlink_to(tmp_path, target_is_directory=True)
    with pytest.raises(LinkRefused):
        files.copy_into(folder / "sub" / "file", dest / "c" / "file", dest)
    assert not (tmp_path / "file").exists()
