"""Compile CasADi Functions to C once and cache the shared libraries on disk.

:func:`compile_function` generates C for a :class:`casadi.Function`, hashes the source (with the
compiler command and the CasADi version), and builds ``<hash>.so`` with the system C compiler in the
cache directory ``$FRBCAS_CACHE`` (default ``~/.cache/frbcas``).  A later call with the same
function finds the library by its hash and loads it with :func:`casadi.external` at no compile
cost.  Libraries are written to a temporary name and renamed, so concurrent processes never load a
half-written file.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import ctypes

import casadi as ca
import numpy as np

#: Compiler flags: -O2 gives nearly all of the speed of -O3 on the straight-line code CasADi writes
#: at a fraction of the compile time; -fPIC/-shared make a loadable library.
CFLAGS = ("-O2", "-fPIC", "-shared")


class CompileError(RuntimeError):
    """The C compiler is missing or failed."""


class CompilerFallbackWarning(UserWarning):
    """No working C compiler: the model runs in CasADi's virtual machine (slower, same results)."""


class CacheDirError(CompileError):
    """``$FRBCAS_CACHE`` (or the default cache folder) cannot hold the compiled libraries."""


def cache_dir() -> Path:
    """Directory of the compiled libraries (created on demand); :class:`CacheDirError` naming
    ``$FRBCAS_CACHE`` when it is a file or cannot be created or written."""
    env = os.environ.get("FRBCAS_CACHE")
    d = Path(env) if env else Path.home() / ".cache" / "frbcas"
    name = f"$FRBCAS_CACHE = {env!r}" if env else f"the cache folder {str(d)!r} (set $FRBCAS_CACHE to move it)"
    if d.exists() and not d.is_dir():
        raise CacheDirError(f"{name} is not a folder; point $FRBCAS_CACHE at a writable folder")
    try:
        d.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-test-", dir=d)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise CacheDirError(f"{name} cannot be used ({err.strerror or err}); point $FRBCAS_CACHE at a writable "
                            "folder") from None
    return d


def _compiler() -> str:
    env = os.environ.get("CC")
    if env:
        if not shutil.which(env.split()[0]):
            raise CompileError(f"$CC = {env!r} is not an executable on PATH")
        return env
    cc = shutil.which("gcc") or shutil.which("cc") or shutil.which("clang")
    if not cc:
        raise CompileError("no C compiler found (gcc, cc or clang on PATH, or $CC)")
    return cc


class CompiledFunction:
    """A compiled CasADi Function called through ctypes on numpy buffers.

    Calling a :class:`casadi.Function` from Python converts every argument and result between
    numpy and DM (about 20-30 microseconds each here), which is more than a whole compiled film
    solve costs.  This wrapper calls the generated C entry point directly on preallocated
    float64 buffers: ``cf(*args)`` takes array-likes of the (dense) input sizes and returns a list
    of new numpy arrays, one per output, flattened column-major as CasADi stores them.
    Not thread-safe (the work buffers are shared); :attr:`casadi` is the same library loaded with
    :func:`casadi.external` for use in CasADi graphs.
    """

    def __init__(self, f: ca.Function, lib_path: Path):
        self.name = f.name()
        self.path = Path(lib_path)
        self.casadi = ca.external(self.name, str(self.path))
        for k in range(f.n_in()):
            if not f.sparsity_in(k).is_dense():
                raise ValueError(f"compiled function {self.name}: input {k} must be dense")
        for k in range(f.n_out()):
            if not f.sparsity_out(k).is_dense():
                raise ValueError(f"compiled function {self.name}: output {k} must be dense")
        self._lib = ctypes.CDLL(str(self.path))
        cint = ctypes.c_longlong
        work = getattr(self._lib, f"{self.name}_work")
        work.argtypes = [ctypes.POINTER(cint)] * 4
        sz = [cint(0) for _ in range(4)]
        if work(*[ctypes.byref(v) for v in sz]) != 0:
            raise CompileError(f"{self.name}_work failed")
        sz_arg, sz_res, sz_iw, sz_w = (int(v.value) for v in sz)
        self._in = [np.zeros(f.nnz_in(k)) for k in range(f.n_in())]
        self._out = [np.zeros(f.nnz_out(k)) for k in range(f.n_out())]
        self._iw = np.zeros(max(sz_iw, 1), dtype=np.int64)
        self._w = np.zeros(max(sz_w, 1))
        dp = ctypes.POINTER(ctypes.c_double)
        self._arg = (dp * max(sz_arg, 1))(*[a.ctypes.data_as(dp) for a in self._in])
        self._res = (dp * max(sz_res, 1))(*[r.ctypes.data_as(dp) for r in self._out])
        fn = getattr(self._lib, self.name)
        fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
        fn.restype = ctypes.c_int
        self._fn = fn
        self._ptrs = (ctypes.cast(self._arg, ctypes.c_void_p), ctypes.cast(self._res, ctypes.c_void_p),
                      self._iw.ctypes.data_as(ctypes.c_void_p), self._w.ctypes.data_as(ctypes.c_void_p))

    def __call__(self, *args):
        if len(args) != len(self._in):
            raise ValueError(f"{self.name} takes {len(self._in)} inputs, got {len(args)}")
        for buf, a in zip(self._in, args):
            buf[:] = a
        if self._fn(*self._ptrs, 0) != 0:
            raise RuntimeError(f"compiled function {self.name} failed")
        return [o.copy() for o in self._out]


def compile_function(f: ca.Function, *, directory: str | os.PathLike | None = None,
                     flags: tuple[str, ...] | None = None) -> CompiledFunction:
    """Return ``f`` compiled to C (loaded from the disk cache when it was compiled before).

    The result evaluates the same expression graph as ``f`` (agreement to round-off): call it on
    numpy arrays, or use its ``.casadi`` Function inside CasADi graphs.
    """
    cc = _compiler()
    d = Path(directory) if directory is not None else cache_dir()
    if directory is not None:
        d.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=d) as tmp:
        cname = f"{f.name()}.c"
        cg = ca.CodeGenerator(cname, {"with_header": False, "casadi_int": "long long int"})
        cg.add(f)
        cwd = os.getcwd()
        try:
            os.chdir(tmp)
            cg.generate()
        finally:
            os.chdir(cwd)
        src = Path(tmp, cname).read_text()
        cflags = CFLAGS if flags is None else tuple(flags)
        key = hashlib.sha256("\n".join([src, cc, " ".join(cflags), ca.__version__]).encode()).hexdigest()[:24]
        lib = d / f"{f.name()}_{key}.so"
        if not lib.exists():
            out = Path(tmp, lib.name)
            res = subprocess.run([cc, *cflags, str(Path(tmp, cname)), "-o", str(out), "-lm"],
                                 capture_output=True, text=True)
            if res.returncode != 0:
                said = (res.stderr or res.stdout).strip()
                raise CompileError(f"compiling {f.name()} failed: the C compiler {cc!r} exited with status "
                                   f"{res.returncode}" + (f":\n{said[-2000:]}" if said else " and printed nothing"))
            os.replace(out, lib)  # atomic on POSIX
    return CompiledFunction(f, lib)
