"""Keep numba's on-disk cache consistent with the package's source.

numba invalidates a cached kernel only when the kernel's own file changes, not when a kernel
it calls (in another module) does: after an edit, a stale compiled loop could run old code.
At first import of the kernels this guard hashes every source file of the package and, when
the hash differs from the one stored beside the cache, deletes the package's cached kernels
(they recompile, a few seconds). Skipped when NUMBA_CACHE_DIR relocates the cache.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_ROOT = Path(__file__).resolve().parent
_STAMP = _ROOT / "__pycache__" / "slung-kernels.sha256"


def ensure_fresh_cache() -> None:
    """Delete the package's numba cache files if any source file changed since they were made."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    digest = hashlib.sha256()
    for path in sorted(_ROOT.rglob("*.py")):
        digest.update(str(path.relative_to(_ROOT)).encode())
        digest.update(path.read_bytes())
    current = digest.hexdigest()
    try:
        if _STAMP.read_text() == current:
            return
    except OSError:
        pass
    for pattern in ("*.nbi", "*.nbc"):
        for stale in _ROOT.rglob(pattern):
            try:
                stale.unlink()
            except OSError:
                pass
    try:
        _STAMP.parent.mkdir(parents=True, exist_ok=True)
        _STAMP.write_text(current)
    except OSError:  # a read-only install: nothing to protect
        pass
