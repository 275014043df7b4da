"""OpenBLAS thread control: the model build runs its small matrix products on one thread."""

from __future__ import annotations

import contextlib
import ctypes
import functools

__all__ = ["single_blas_thread", "openblas_thread_controls"]

# (get, set) thread-count functions of the OpenBLAS builds numpy and scipy ship
_OPENBLAS_THREAD_FUNCS = (
    ("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
    ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
    ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
    ("openblas_get_num_threads", "openblas_set_num_threads"),
)


@functools.lru_cache(maxsize=1)
def openblas_thread_controls() -> tuple:
    """(get, set) ctypes functions of every OpenBLAS loaded in this process (Linux; else ())."""
    try:
        with open("/proc/self/maps") as f:
            paths = sorted({ln.split(maxsplit=5)[5].strip() for ln in f
                            if "openblas" in ln.lower() and len(ln.split(maxsplit=5)) == 6})
    except OSError:
        return ()
    out = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for get_name, set_name in _OPENBLAS_THREAD_FUNCS:
            get, set_ = getattr(lib, get_name, None), getattr(lib, set_name, None)
            if get is not None and set_ is not None:
                get.restype = ctypes.c_int
                set_.argtypes = [ctypes.c_int]
                out.append((get, set_))
                break
    return tuple(out)


@contextlib.contextmanager
def single_blas_thread():
    """Run the block with OpenBLAS on one thread, then restore its thread counts.

    The build multiplies and exponentiates matrices of 60-300 rows, too small for
    threaded BLAS: on 2 cores OpenBLAS's threads made the build 8x slower when the
    machine was idle and up to 100x slower when other processes used the cores.
    """
    ctl = openblas_thread_controls()
    saved = [get() for get, _ in ctl]
    for _, set_ in ctl:
        set_(1)
    try:
        yield
    finally:
        for (_, set_), n in zip(ctl, saved):
            set_(max(1, n))
