"""Reading a user's text file, with one clear error for each way it can fail."""
from __future__ import annotations

import os
import stat

from ocplan.errors import InputError, Span

#: The largest input file ocplan reads (64 MiB; the largest IPC problems are a
#: few MiB).  Beyond it ``read_text`` refuses the file instead of reading it.
MAX_INPUT_BYTES = 64 * 1024 * 1024

_BOM = b"\xef\xbb\xbf"
_GZIP_MAGIC = b"\x1f\x8b"
# O_NONBLOCK: should the path become a FIFO between the stat and the open, the
# open does not wait for a writer (the fstat after it refuses the FIFO).
_OPEN_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)


def _not_a_file(mode: int) -> str | None:
    """What a file of this mode is, when it is not a regular file."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a named pipe (FIFO)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a special file"


def check_input_file(path: str | os.PathLike, kind: str) -> os.stat_result:
    """The ``os.stat`` of ``path`` if it is a regular file ocplan may read (at most
    MAX_INPUT_BYTES); otherwise an InputError, without opening it (a FIFO would
    block, a device such as /dev/zero never ends)."""
    p = os.fspath(path)
    try:
        st = os.stat(p)
    except (OSError, ValueError) as e:
        raise _open_error(e, p, kind) from None
    _check_mode(st, p, kind)
    return st


def _open_error(e: Exception, p: str, kind: str) -> InputError:
    """The one-line error for an exception of ``os.stat`` or ``os.open``."""
    if isinstance(e, FileNotFoundError):
        return InputError(f"{kind} file not found", source=p)
    if isinstance(e, NotADirectoryError):
        return InputError(f"{kind} file not found (a parent is not a directory)", source=p)
    if isinstance(e, IsADirectoryError):
        return InputError(f"is a directory, not a {kind} file", source=p)
    if isinstance(e, ValueError):  # an embedded NUL character
        return InputError(f"not a valid file name for a {kind} file", source=repr(p))
    return InputError(f"cannot read {kind} file: {e.strerror}", source=p)


def _check_mode(st: os.stat_result, p: str, kind: str) -> None:
    what = _not_a_file(st.st_mode)
    if what is not None:
        raise InputError(f"is {what}, not a {kind} file", source=p)
    if st.st_size > MAX_INPUT_BYTES:
        raise InputError(f"{kind} file too large ({st.st_size:,} bytes; the limit is "
                         f"{MAX_INPUT_BYTES // (1024 * 1024)} MiB)", source=p)


def _read_bytes(p: str, kind: str) -> bytes:
    """The bytes of ``p``, a regular file of at most MAX_INPUT_BYTES."""
    check_input_file(p, kind)
    try:
        fd = os.open(p, _OPEN_FLAGS)
    except OSError as e:
        raise _open_error(e, p, kind) from None
    try:
        with open(fd, "rb") as f:
            st = os.fstat(f.fileno())
            _check_mode(st, p, kind)  # the file opened is the one checked
            # Its size and one byte more (to see it grow): read(MAX_INPUT_BYTES + 1)
            # would allocate 64 MiB up front, past a tight --memory-limit's hard cap.
            data = f.read(st.st_size + 1)
            if len(data) > st.st_size:
                data += f.read(MAX_INPUT_BYTES + 1 - len(data))
    except OSError as e:
        raise InputError(f"cannot read {kind} file: {e.strerror}", source=p) from None
    if len(data) > MAX_INPUT_BYTES:  # it grew after the check
        raise InputError(f"{kind} file too large (more than {MAX_INPUT_BYTES // (1024 * 1024)} "
                         f"MiB)", source=p)
    return data


def _decode(data: bytes, p: str) -> str:
    if data.startswith(_BOM):
        data = data[len(_BOM):]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"not a text file: invalid UTF-8 (byte 0x{data[e.start]:02x})",
                         _position(data, e.start, p)) from None


def read_text(path: str | os.PathLike, kind: str) -> str:
    """The UTF-8 text of ``path`` (a byte-order mark at its start is dropped);
    ``kind`` names the file in messages ("PDDL", "plan").  Only a regular file
    of at most MAX_INPUT_BYTES is read."""
    p = os.fspath(path)
    return _decode(_read_bytes(p, kind), p)


def _gunzip(data: bytes, p: str, kind: str) -> bytes:
    """``data`` decompressed, at most MAX_INPUT_BYTES of it."""
    import zlib

    inflate = zlib.decompressobj(wbits=31)  # gzip header and trailer
    try:
        out = inflate.decompress(data, MAX_INPUT_BYTES + 1)
    except zlib.error as e:
        raise InputError(f"not a {kind} file: damaged gzip data ({e})", source=p) from None
    if len(out) > MAX_INPUT_BYTES:
        raise InputError(f"{kind} file too large once decompressed (more than "
                         f"{MAX_INPUT_BYTES // (1024 * 1024)} MiB)", source=p)
    if not inflate.eof:
        raise InputError(f"not a {kind} file: truncated gzip data", source=p)
    return out


def _position(data: bytes, offset: int, source: str) -> Span:
    """The line and column (in characters, as the PDDL reader counts them) of
    byte ``offset``, where everything before it is valid UTF-8."""
    line_start = data.rfind(b"\n", 0, offset) + 1
    line = data.count(b"\n", 0, line_start) + 1
    col = len(data[line_start:offset].decode("utf-8", errors="replace")) + 1
    return Span(source, line, col)


def read_json(path: str | os.PathLike, kind: str):
    """The JSON value in ``path`` (read as ``read_text`` does, gzip-compressed
    or not); a syntax error is an InputError at its line and column."""
    import json

    p = os.fspath(path)
    data = _read_bytes(p, kind)
    if data.startswith(_GZIP_MAGIC):
        data = _gunzip(data, p, kind)
    text = _decode(data, p)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"{e.lineno}:{e.colno}: not a {kind} file: not valid JSON: {e.msg}",
                         source=os.fspath(path)) from None
