"""The one compiler decorator of every compiled kernel: numba's options set in one place.

Every kernel is ``@jit``: numba's nopython mode, cached on disk (the first run after an
install or a change of the sources compiles, later runs load), no fast-math (results are
the same to the last bit as the same operations in Python, which the golden trajectories
check), and numpy's error model (a division by zero gives inf or nan, which the run
loop's finiteness checks report, instead of a Python exception in the middle of a kernel).

The cache lives in a folder keyed by a hash of the source files kernels can depend on,
not beside each source: numba checks only a kernel's own file, so a kernel calling another
file's kernel (or reading its module constants) would otherwise keep stale machine code
after that file changed (numba issue 1833). The key covers every file that defines a
kernel (``@jit``) and every chute module those files import, transitively, with the
packages' ``__init__`` files (:func:`_kernel_sources`): a kernel can only reach names its
module imports. An edit of a node, the recorder, a message packer, the studies or the
command line leaves the cache valid; an edit of the physics recompiles it. Default
``$XDG_CACHE_HOME/chute/numba/<checkout>/<key>`` (``~/.cache``), ``<checkout>`` a hash of the installed sources' folder; a ``NUMBA_CACHE_DIR`` set by the
user is the parent instead.

Only the newest few source keys of the same checkout are kept (another checkout's cache,
e.g. a second clone or git worktree, is never removed). :func:`notice_compiling` says once on stderr that the
kernels are being compiled when they have no cache yet.

``NUMBA_DISABLE_JIT=1`` in the environment runs the same source uncompiled, for
debugging with pdb or print; the test suite runs one file that way.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
from pathlib import Path

import numba

__all__ = ["jit", "DISABLED", "CACHE_DIR", "SOURCE_KEY", "notice_compiling"]

OPTIONS = dict(nopython=True, cache=True, fastmath=False, error_model="numpy", nogil=True)
DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")
_PACKAGES = ("chute_common", "chute_env", "chute_sim")    # every file: kernels and constants
_UPPER = ("chute_analysis",)        # only its files that define kernels
_KEEP = 3                   # cache folders kept: this key's and the two newest others


_KERNEL = re.compile(rb"^[ \t]*@jit\b", re.M)
_IMPORT = re.compile(rb"^[ \t]*(?:from[ \t]+(chute_\w+(?:\.\w+)*)[ \t]+import[ \t]+"
                     rb"(\([^)]*\)|[^\n#]+)|import[ \t]+(chute_\w+(?:\.\w+)*))", re.M)


def _kernel_files(root: Path) -> dict:
    """{path relative to root (posix): bytes} of the files kernels can depend on: every
    file that defines one (``@jit``), and what those import from the chute packages,
    transitively (a kernel can read only names its module imports), with the packages'
    ``__init__`` files on the way. Read once, no file system lookups per name: this runs
    at every process's start."""
    files = {p.relative_to(root).as_posix(): p.read_bytes()
             for pkg in (*_PACKAGES, *_UPPER) for p in (root / pkg).rglob("*.py")}

    def module(dotted: str):
        base = dotted.replace(".", "/")
        for rel in (base + ".py", base + "/__init__.py"):
            if rel in files:
                return rel
        return None
    todo = [rel for rel, data in files.items() if b"@jit" in data and _KERNEL.search(data)]
    seen = {}
    while todo:
        rel = todo.pop()
        if rel in seen or rel not in files:
            continue
        seen[rel] = files[rel]
        parts = rel.split("/")
        todo += ["/".join(parts[:k] + ["__init__.py"]) for k in range(1, len(parts))]
        for frm, names, plain in _IMPORT.findall(files[rel]):
            dotted = (frm or plain).decode()
            todo.append(module(dotted))
            for name in re.findall(rb"\w+", re.sub(rb"\s+as\s+\w+", b"", names)):
                todo.append(module(f"{dotted}.{name.decode()}"))        # a submodule
    return dict(sorted(seen.items()))


def _kernel_sources(root: Path) -> list:
    """The paths of :func:`_kernel_files`, sorted."""
    return [root / rel for rel in _kernel_files(root)]


def _source_key(root: Path | None = None) -> str:
    """Hash of the .py files kernels can depend on (:func:`_kernel_files`: names and
    bytes), 16 hex digits; ``root``: the sources' folder (default: these)."""
    root = Path(__file__).resolve().parents[1] if root is None else root
    digest = hashlib.sha256()
    for rel, data in _kernel_files(root).items():
        digest.update(rel.encode())
        digest.update(data)
    return digest.hexdigest()[:16]


def _cache_dir(key: str) -> Path:
    parent = os.environ.get("NUMBA_CACHE_DIR")
    if not parent:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        parent = os.path.join(base, "chute", "numba")
    checkout = hashlib.sha256(str(Path(__file__).resolve().parents[1]).encode()).hexdigest()[:12]
    return Path(parent) / checkout / key


def _prune(folder: Path) -> None:
    """Remove the cache folders of all but the newest older sources (best effort)."""
    try:
        others = sorted((p for p in folder.parent.iterdir() if p.is_dir() and p != folder),
                        key=lambda p: p.stat().st_mtime, reverse=True)
        for old in others[_KEEP - 1:]:
            shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass


def _arraymath_without_scipy_linalg() -> None:
    """Import numba's array-math registry without importing all of scipy.linalg.

    numba's first compile or cache load imports ``numba.np.arraymath``, which checks once
    that a BLAS exists by importing ``scipy.linalg.cython_blas``; that imports the whole
    ``scipy.linalg`` package, 0.3 s of every command's start-up here, although no kernel
    calls BLAS or LAPACK. The check is answered instead by the extension's file being
    there (the same yes or no); numba's own check is put back straight after, so a later
    ``np.dot`` or ``np.linalg`` kernel still imports what it needs.
    """
    if DISABLED or "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    try:
        import importlib.machinery

        import numba.np.linalg as nplinalg
        import scipy
    except ImportError:
        return
    folder = Path(scipy.__file__).parent / "linalg"
    if not any((folder / f"cython_blas{suffix}").exists()
               for suffix in importlib.machinery.EXTENSION_SUFFIXES):
        return                  # numba's own check decides (and finds no BLAS)
    real = nplinalg.ensure_blas

    def blas_present() -> None:
        nplinalg._check_lapack_int_width()

    nplinalg.ensure_blas = blas_present
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        nplinalg.ensure_blas = real


SOURCE_KEY = _source_key()
CACHE_DIR = _cache_dir(SOURCE_KEY)
# numba reads config.CACHE_DIR when a kernel's cache is created, i.e. at decoration time
numba.config.CACHE_DIR = str(CACHE_DIR)
if not DISABLED and not CACHE_DIR.exists():
    _prune(CACHE_DIR)
_arraymath_without_scipy_linalg()

_noticed = False


def notice_compiling(*kernels, estimate_s: float = 40.0) -> bool:
    """Say once on stderr that the kernels are being compiled, when any of ``kernels`` has
    no cache yet (the first run after an install or a change of the sources); returns
    whether it said so. ``estimate_s``: the cold start ``bench/run.py`` measures on the
    project's 2-core machine (37.5-47.5 s; the notice said 25 s until 0.2)."""
    global _noticed
    if DISABLED or _noticed:
        return False
    try:
        cold = any(not os.path.exists(k._cache._cache_file._index_path) for k in kernels)
    except AttributeError:        # numba's cache layout changed: say nothing
        return False
    if cold:
        _noticed = True
        sys.stderr.write(f"chute: compiling the physics (once after install, "
                         f"~{estimate_s:.0f} s)\n")
        sys.stderr.flush()
    return cold


def jit(fn=None, **overrides):
    """``numba.njit`` with the project's options; use as ``@jit`` or ``@jit(inline=...)``."""
    options = dict(OPTIONS, **overrides)
    if fn is None:
        return lambda f: numba.jit(f, **options)
    return numba.jit(fn, **options)
