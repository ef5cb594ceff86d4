"""A thread map that an interrupt stops at once: the runs not yet started are dropped."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["thread_map"]

T = TypeVar("T")
R = TypeVar("R")


def thread_map(fn: Callable[[T], R], items: Iterable[T], threads: int) -> list[R]:
    """``[fn(i) for i in items]`` in ``threads`` threads, in order. On an exception or Ctrl-C
    the calls not yet started are cancelled (``with ThreadPoolExecutor`` would run them all
    first) and the caller is not kept waiting for those already running (a kernel compiling
    in one can take seconds; the CLI's interrupt exits without them)."""
    pool = ThreadPoolExecutor(threads)
    try:
        futures = [pool.submit(fn, i) for i in items]
        out = [f.result() for f in futures]
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return out
