"""Reading a user's text file, with one clear error for each way it can fail."""
from __future__ import annotations

import os

from ocplan.errors import InputError


def read_text(path: str | os.PathLike, kind: str) -> str:
    """The UTF-8 text of ``path``; ``kind`` names the file in messages ("PDDL", "plan")."""
    p = os.fspath(path)
    try:
        with open(p, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise InputError(f"{kind} file not found", source=p) from None
    except IsADirectoryError:
        raise InputError(f"is a directory, not a {kind} file", source=p) from None
    except OSError as e:
        raise InputError(f"cannot read {kind} file: {e.strerror}", source=p) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"not a text file (invalid UTF-8 at byte {e.start})", source=p) from None
