"""The files of the workflow's folders, read and written one way everywhere: a record opened
without following a symbolic link and only if it is a regular file (a FIFO would block the
reader), JSON read with a nesting limit and named in every error, a file written through a
temporary file and a rename (a reader, or a full disk, never leaves a partial or empty file),
a name a record gives checked to be a plain name inside the record's own folder."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import stat
from pathlib import Path

from mbs.errors import Refused

# deepest nesting of lists and objects a record may hold: the records nest 4 deep (summary.json's
# profiles), a config 3 (a class table in a section); far below the 1000 frames Python's
# recursive readers and writers stop at
MAX_NESTING = 32
NAME_MAX = 255              # bytes of one path component (Linux's NAME_MAX, most file systems)
PATH_MAX = 4096             # bytes of a whole path (Linux's PATH_MAX)


class RecordError(ValueError):
    """A record (or another file the workflow reads) is not what it must be: unreadable, not
    JSON, nested too deep, a field of the wrong type or outside its range, a file name that
    leaves its folder. The message names the file and the field."""


class LinkRefused(Refused):
    """A file or folder the workflow would write through is a symbolic link."""


def shown(value) -> str:
    """A value as an error quotes it: JSON's null, else its repr, cut to 60 characters."""
    return "null" if value is None else repr(value)[:60]


def is_plain_name(name) -> bool:
    """A name that stays inside the folder it is joined to: one path component, not . or ..,
    no NUL, at most NAME_MAX bytes."""
    return (isinstance(name, str) and name not in ("", ".", "..") and "/" not in name
            and "\0" not in name and len(os.fsencode(name)) <= NAME_MAX)


def _open(path: Path, flags: int, mode: int = 0o666) -> int:
    """os.open without following a link at the path's last component; LinkRefused if it is
    one."""
    try:
        return os.open(path, flags | os.O_NOFOLLOW | os.O_CLOEXEC, mode)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise LinkRefused(f"{path}: a symbolic link; mbs neither reads nor writes a file "
                              "of its folders through one (remove it)") from None
        raise


def _regular(fd: int, path: Path) -> None:
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise RecordError(f"{path}: not a regular file (a FIFO, device or folder); not read")


def open_regular(path):
    """A regular file opened for reading (binary), without following a link and without
    blocking: a FIFO, device or folder is RecordError, not waited on; FileNotFoundError if
    there is none."""
    path = Path(path)
    try:
        fd = _open(path, os.O_RDONLY | os.O_NONBLOCK)
    except LinkRefused as exc:
        raise RecordError(str(exc)) from None
    _regular(fd, path)
    return os.fdopen(fd, "rb")


def read_bytes(path) -> bytes:
    """A regular file's bytes (open_regular)."""
    with open_regular(path) as handle:
        return handle.read()


def nesting(value, limit: int = MAX_NESTING) -> int:
    """How deep lists and objects nest in a value read from JSON or TOML (a scalar: 0), counted
    without recursion and only up to limit + 1."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (dict, list, tuple)):
            deepest = max(deepest, depth)
            if depth > limit:
                return depth
            stack.extend((v, depth + 1) for v in (item.values() if isinstance(item, dict)
                                                  else item))
    return deepest


def check_nesting(value, where: str, limit: int = MAX_NESTING) -> None:
    """RecordError naming `where` if value nests deeper than limit."""
    if nesting(value, limit) > limit:
        raise RecordError(f"{where}: nested deeper than {limit} levels of lists and tables; "
                          "not a record mbs wrote")


def parse_json(text: str | bytes, where: str):
    """JSON text as Python values; RecordError naming `where` if it is not JSON or nests
    deeper than MAX_NESTING."""
    try:
        value = json.loads(text)
    except RecursionError:
        raise RecordError(f"{where}: nested deeper than {MAX_NESTING} levels of lists and "
                          "tables; not a record mbs wrote") from None
    except ValueError as exc:           # JSONDecodeError, not UTF-8
        raise RecordError(f"{where}: not readable JSON ({type(exc).__name__}: "
                          f"{str(exc)[:80]})") from None
    check_nesting(value, where)
    return value


def read_json(path):
    """The JSON value in a file (read_bytes: a regular file, no link followed);
    FileNotFoundError if there is none, RecordError naming the file if it cannot be read as
    JSON or nests too deep (another OSError, as a read-only or failing disk gives, as it
    is)."""
    return parse_json(read_bytes(path), str(path))


def _temporary(path: Path) -> Path:
    """A temporary name beside path, hidden, ending as path does (a writer that picks its
    format from the suffix, as matplotlib's does, still sees it)."""
    return path.with_name(f".{path.name}.{os.getpid()}.tmp{path.suffix}")


@contextlib.contextmanager
def replaced(path):
    """A temporary path beside `path` for a writer that takes a path (matplotlib, csv): when
    the block ends without error it replaces `path` (a rename: a link at `path` is replaced,
    never followed); on an error it is removed and `path` stays as it was. The temporary file
    is created empty here, exclusively (no link followed)."""
    path = Path(path)
    tmp = _temporary(path)
    try:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()                # a temporary file of a killed process of this pid
        os.close(_open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL))
    except OSError as exc:
        raise _naming(exc, tmp, path) from None
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError):
            raise _naming(exc, tmp, path) from None
        raise


def _naming(exc: OSError, tmp: Path, path: Path) -> OSError:
    """The error of writing a temporary file as the error of writing the file it stands for
    (a read-only or full disk is said of the file the user knows)."""
    if exc.filename in (None, str(tmp)) and exc.errno is not None:
        return type(exc)(exc.errno, exc.strerror, str(path))
    return exc


def write_atomic(path, data: str | bytes) -> None:
    """Write a file whole or not at all: into a temporary file created exclusively beside it
    (no link followed), then renamed over it. On an error (a full disk) the temporary file is
    removed and the old file stays."""
    payload = data.encode() if isinstance(data, str) else data
    with replaced(path) as tmp:
        fd = _open(tmp, os.O_WRONLY | os.O_TRUNC)
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)


def open_append(path):
    """A file opened for appending (a log), created if it is not there, never through a
    link."""
    return os.fdopen(_open(Path(path), os.O_WRONLY | os.O_APPEND | os.O_CREAT), "ab")


def open_lock(path):
    """A lock file opened for flock: created if it is not there, never through a link, and
    only if it is a regular file (a FIFO would block)."""
    path = Path(path)
    fd = _open(path, os.O_RDWR | os.O_CREAT | os.O_NONBLOCK)
    try:
        _regular(fd, path)
    except RecordError as exc:
        raise Refused(str(exc)) from None
    return os.fdopen(fd, "rb+", buffering=0)


def refuse_links(directory) -> None:
    """LinkRefused if an entry of `directory` is a symbolic link: a folder a command writes
    holds none, so no file the engine or mbs creates there lands elsewhere."""
    directory = Path(directory)
    with os.scandir(directory) as entries:
        for entry in entries:
            if entry.is_symlink():
                raise LinkRefused(f"{directory / entry.name}: a symbolic link in a folder mbs "
                                  "writes; mbs writes no file through one (remove it)")


def check_path_length(path, where: str = "") -> None:
    """Refused naming the part of `path` (absolute) that the file system cannot hold: a name
    over NAME_MAX bytes, or the whole over PATH_MAX."""
    full = Path(path).absolute()
    label = f"{where} {path}" if where else str(path)
    for part in full.parts:
        size = len(os.fsencode(part))
        if size > NAME_MAX:
            raise Refused(f"{label}: the name {part[:24]!r}... has {size} bytes, more than the "
                          f"{NAME_MAX} a file system takes")
    if len(os.fsencode(str(full))) > PATH_MAX:
        raise Refused(f"{label}: the path has more than the {PATH_MAX} bytes a file system takes")


def no_link_below(path, root) -> bool:
    """Whether neither `path` nor a folder between `root` and it is a symbolic link (so the
    file is root's own, not one a link brings in)."""
    path, root = Path(path), Path(root)
    here = root
    for part in path.relative_to(root).parts:
        here = here / part
        if here.is_symlink():
            return False
    return True


def copy_into(source, target, root) -> None:
    """Copy a file to `target` inside `root`, making the folders between, whole and never
    through a link: LinkRefused if a folder between root and target is one."""
    source, target, root = Path(source), Path(target), Path(root)
    root.mkdir(parents=True, exist_ok=True)
    folder = root
    for part in target.relative_to(root).parent.parts:
        folder = folder / part
        if folder.is_symlink():
            raise LinkRefused(f"{folder}: a symbolic link; mbs copies no file through one "
                              "(remove it)")
        folder.mkdir(exist_ok=True)
    with replaced(target) as tmp:
        shutil.copy2(source, tmp)
