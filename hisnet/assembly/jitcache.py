"""Where numba keeps hisnet's compiled kernel, and whether a run will have to compile it.

numba caches a compiled function beside its source (``__pycache__``) unless it is told otherwise.
For an installed package that is the wrong place: the files outlive the package (pip's uninstall
leaves them, and the leftover folder then shadows a later editable install as a namespace package),
and a read-only site-packages makes every process compile again. hisnet therefore points numba at a
per-user cache folder, by the platform's convention:

- Linux and other Unix: ``$XDG_CACHE_HOME/hisnet/numba`` (``~/.cache/hisnet/numba``),
- macOS: ``~/Library/Caches/hisnet/numba``,
- Windows: ``%LOCALAPPDATA%\\hisnet\\Cache\\numba``.

``NUMBA_CACHE_DIR``, when set, wins (numba reads it itself). A folder that cannot be written is
replaced by one in the temporary directory, so the kernel is still cached, never in the package.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

_configured: str | None = None


def user_cache_dir() -> Path:
    """The platform's per-user cache folder for hisnet's numba files (not created here)."""
    home = Path.home()
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or home / "AppData" / "Local")
        return base / "hisnet" / "Cache" / "numba"
    if sys.platform == "darwin":
        return home / "Library" / "Caches" / "hisnet" / "numba"
    base = Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache")
    return base / "hisnet" / "numba"


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def configure() -> str:
    """Point numba's cache at the user's cache folder (once per process) and return that folder.

    Call it before numba compiles anything of hisnet's. The choice goes into the environment too, so
    worker processes started later (parameter studies) use the same folder."""
    global _configured
    if _configured is not None:
        return _configured
    chosen = os.environ.get("NUMBA_CACHE_DIR")
    if not chosen:
        path = user_cache_dir()
        if not _writable(path):
            path = Path(tempfile.gettempdir()) / f"hisnet-numba-{_user_tag()}"
            path.mkdir(parents=True, exist_ok=True)
        chosen = str(path)
        os.environ["NUMBA_CACHE_DIR"] = chosen
    if "numba" in sys.modules:  # imported already (by the user): numba read its config then
        from numba.core import config

        config.CACHE_DIR = chosen
    _configured = chosen
    return chosen


def _user_tag() -> str:
    try:
        return str(os.getuid())
    except AttributeError:  # Windows
        return os.environ.get("USERNAME", "user")


def is_cached(source: str | os.PathLike, functions: tuple[str, ...]) -> bool:
    """Whether numba's cache already holds an index for each of ``functions`` of the module file
    ``source``, newer than the file: if not, the next use compiles them (some 10-15 s)."""
    from numba.core.caching import UserProvidedCacheLocator

    src = Path(source)
    folder = Path(configure()) / UserProvidedCacheLocator.get_suitable_cache_subpath(str(src))
    if not folder.is_dir():
        return False
    stem = src.stem
    mtime = src.stat().st_mtime
    for name in functions:
        hits = list(folder.glob(f"{stem}.{name}-*.nbi"))
        if not hits or max(h.stat().st_mtime for h in hits) < mtime:
            return False
    return True
