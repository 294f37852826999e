"""TLS and token inputs of :class:`~slithers.Client`: PEM bytes or files, and token files."""

from __future__ import annotations

import os
from typing import Optional, Union

from .errors import InvalidArgument


def _pem(value: Optional[Union[str, bytes, "os.PathLike[str]"]], what: str) -> Optional[bytes]:
    """PEM bytes as given, or read from the file named by a str / path."""
    if value is None:
        return None
    if isinstance(value, bytes):
        data = value
    else:
        try:
            with open(value, "rb") as f:
                data = f.read()
        except OSError as e:
            raise InvalidArgument(f"{what}: cannot read '{os.fspath(value)}': {e.strerror}") from None
    if b"-----BEGIN " not in data:
        raise InvalidArgument(f"{what}: not a PEM file (no '-----BEGIN' line)")
    return data


def _token_from_file(path: Union[str, "os.PathLike[str]"]) -> str:
    """The first line that is neither blank nor a '#' comment; its first field (as the CLI)."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            for line in f:
                line = line.strip()
                if line and not line.startswith("#"):
                    return line.split()[0]
    except OSError as e:
        raise InvalidArgument(f"token_file: cannot read '{os.fspath(path)}': {e.strerror}") from None
    raise InvalidArgument(f"token_file: '{os.fspath(path)}' holds no token")
