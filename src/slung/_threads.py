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
    first); only those already running are waited for."""
    pool = ThreadPoolExecutor(threads)
    try:
        futures = [pool.submit(fn, i) for i in items]
        return [f.result() for f in futures]
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
