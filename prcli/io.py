"""Atomic file writes (a finished output is either the old file or the complete new one) and the repository root."""

from __future__ import annotations

import contextvars
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import yaml

from prcli.errors import PrcliError

#: the checkout prcli runs from: envs/, configs/ and results/paper_reference.yaml are found here
REPO_ROOT = Path(__file__).resolve().parents[1]


#: (temporary file, target) pairs held back by an active :func:`no_clobber` block
_STAGED: contextvars.ContextVar[list[tuple[Path, Path]] | None] = contextvars.ContextVar("prcli_staged", default=None)
#: the targets whose last write in this process found the same content there and left the file as it was
_UNCHANGED: set[Path] = set()


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: the mode of every file written here: what ``open()`` would give (0644 under the usual umask 022), never
#: ``mkstemp``'s private 0600, so that results are readable by whoever the directory is shared with
FILE_MODE = 0o666 & ~_umask()


def _same_content(a: Path, b: Path) -> bool:
    try:
        return a.stat().st_size == b.stat().st_size and a.read_bytes() == b.read_bytes()
    except OSError:
        return False


def _settle(tmp: Path, path: Path) -> None:
    """Move ``tmp`` onto ``path``, or drop it if ``path`` already holds the same bytes (its mtime is kept)."""
    if path.is_file() and _same_content(tmp, path):
        tmp.unlink(missing_ok=True)
        _UNCHANGED.add(path.absolute())
        return
    os.replace(tmp, path)
    _UNCHANGED.discard(path.absolute())


def atomic_write(path: Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it into place.

    The file gets :data:`FILE_MODE`. A target that already holds the same content is left untouched
    (:func:`wrote` then says "unchanged"). Inside a :func:`no_clobber` block the rename waits for the
    end of the block.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    tmp = Path(tmp_name)
    staged = _STAGED.get()
    try:
        write(tmp)
        os.chmod(tmp, FILE_MODE)
        if staged is not None:
            staged.append((tmp, path))
            return path
        _settle(tmp, path)
    finally:
        if staged is None or (tmp, path) not in staged:
            tmp.unlink(missing_ok=True)
    return path


def unchanged(path: Path) -> bool:
    """Whether the last :func:`atomic_write` of ``path`` in this process found the same content there."""
    return Path(path).absolute() in _UNCHANGED


def wrote(path: Path, what: str | None = None) -> str:
    """``"wrote PATH"``, or ``"unchanged PATH"`` when its last :func:`atomic_write` found the same content there.

    ``what`` replaces the path in the message (e.g. several files named by one of them).
    """
    return f"{'unchanged' if unchanged(path) else 'wrote'} {what or path}"


@contextmanager
def no_clobber(force: bool = False, hint: str = "write elsewhere with --out") -> Iterator[None]:
    """All-or-nothing outputs that never silently replace a file with different content.

    Every :func:`atomic_write` in the block is held back; at its end, if any target exists with other
    content and not ``force``, nothing is written and a ``PrcliError`` names the file. Identical
    targets are left untouched.
    """
    staged: list[tuple[Path, Path]] = []
    token = _STAGED.set(staged)

    def drop() -> None:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)

    try:
        yield
    except BaseException:
        drop()
        raise
    finally:
        _STAGED.reset(token)
    conflicts = [dst for tmp, dst in staged if dst.is_file() and dst.read_bytes() != tmp.read_bytes()]
    if conflicts and not force:
        drop()
        more = f" (and {len(conflicts) - 1} more)" if len(conflicts) > 1 else ""
        raise PrcliError(
            f"{conflicts[0]} exists with different content{more}; nothing written: {hint}, or pass --force to replace it"
        )
    for tmp, dst in staged:
        _settle(tmp, dst)


def atomic_write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""

    def write(tmp: Path) -> None:
        tmp.write_text(text)

    return atomic_write(path, write)


def atomic_write_png(fig: Any, path: Path, dpi: int = 120) -> Path:
    """Save a matplotlib figure to ``path`` as PNG with :func:`atomic_write`, then close it."""
    import matplotlib.pyplot as plt

    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"))
    plt.close(fig)
    return path


def atomic_write_json(path: Path, obj: Any) -> Path:
    """Write ``obj`` as indented JSON to ``path`` atomically."""
    return atomic_write_text(path, json.dumps(obj, indent=2) + "\n")


def read_yaml_mapping(path: Path, what: str) -> dict[str, Any]:
    """A YAML file that must hold a mapping; ``PrcliError`` naming ``what`` if missing, invalid or not a mapping."""
    if not Path(path).is_file():
        raise PrcliError(f"{what} {str(path)!r} does not exist")
    try:
        data = yaml.safe_load(Path(path).read_text()) or {}
    except yaml.YAMLError as e:
        raise PrcliError(f"{path}: not valid YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise PrcliError(f"{path}: expected a mapping of keys, got {type(data).__name__}")
    return data
