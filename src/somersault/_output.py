"""Body layer (its helpers): files that appear whole or not at all.

Every file the presentation layer writes (figures, animations, the report) is
first written under a temporary name in the same folder and renamed into place
with :func:`os.replace` once it is complete, so an interrupted or failed run
never leaves a truncated file under the final name, and a complete file from
an earlier run stays untouched until its replacement is ready.
"""

from __future__ import annotations

import os
import secrets
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path", "partial_name", "write_text_atomically"]

PARTIAL_MARK = ".partial-"
"""Part of every temporary name: ``.<stem>.partial-<random><suffix>``."""


def partial_name(final: Path) -> Path:
    """A fresh temporary path beside ``final`` that ends with the same extension.

    The extension stays last (``.fig2.partial-3f9a0c1d.png`` for ``fig2.png``)
    so that writers choosing their format by the extension (matplotlib,
    Pillow, ffmpeg) pick the right one; the leading dot hides it from
    ordinary listings.
    """
    final = Path(final)
    return final.with_name(f".{final.stem}{PARTIAL_MARK}{secrets.token_hex(4)}{final.suffix}")


@contextmanager
def atomic_path(final: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write ``final`` to; move it into place when the block ends.

    Parameters
    ----------
    final : str or Path
        The file to produce. Its folder must exist.

    Yields
    ------
    Path
        A path in the same folder (see :func:`partial_name`). The block must
        create the file there.

    Notes
    -----
    When the block completes, the temporary file replaces ``final``
    atomically (:func:`os.replace`, same file system). When it raises
    anything at all (``KeyboardInterrupt`` included), the temporary file is
    deleted and ``final`` is left as it was.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> with atomic_path(folder / "note.txt") as path:
    ...     _ = path.write_text("done")
    >>> sorted(p.name for p in folder.iterdir())
    ['note.txt']
    """
    final = Path(final)
    temporary = partial_name(final)
    try:
        yield temporary
        os.replace(temporary, final)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def write_text_atomically(final: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``final`` through :func:`atomic_path`; return ``final``."""
    final = Path(final)
    with atomic_path(final) as path:
        path.write_text(text, encoding="utf-8")
    return final
