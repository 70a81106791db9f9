"""Progress bars for long calls (``progress=True``): tqdm's when it is installed, else
a small one of our own on stderr in the same style."""

from __future__ import annotations

import sys
import time
from typing import Any, Callable, Optional, Tuple, Union

Progress = Union[bool, None, Callable[[int, int], Any]]


class _Bar:
    """``desc  37%|#######     | 370,000/1,000,000 [00:02<00:03, 185,000 pt/s]`` on stderr."""

    def __init__(self, total: int, desc: str) -> None:
        self.total, self.desc, self.start, self.n = total, desc, time.monotonic(), 0

    def update_to(self, done: int) -> None:
        self.n = min(done, self.total)
        dt = max(time.monotonic() - self.start, 1e-9)
        rate = self.n / dt
        frac = self.n / self.total if self.total else 1.0
        filled = int(frac * 20)
        eta = (self.total - self.n) / rate if rate > 0 else 0.0
        sys.stderr.write(
            f"\r{self.desc} {frac:4.0%}|{'#' * filled}{' ' * (20 - filled)}| {self.n:,}/{self.total:,}"
            f" [{_clock(dt)}<{_clock(eta)}, {rate:,.0f} pt/s]"
        )
        sys.stderr.flush()

    def close(self) -> None:
        self.update_to(self.total)
        sys.stderr.write("\n")
        sys.stderr.flush()


def _clock(s: float) -> str:
    s = int(s)
    return f"{s // 60:02d}:{s % 60:02d}"


def bar(progress: Progress, total: int, desc: str) -> Tuple[Optional[Callable[[int], None]], Callable[[], None]]:
    """The callback the native call gets (``None``: no progress) and what to run at the end."""
    if progress is None or progress is False:
        return None, lambda: None
    if callable(progress) and progress is not True:
        user = progress
        return (lambda done: user(done, total)), lambda: user(total, total)
    try:
        from tqdm.auto import tqdm  # type: ignore[import-untyped]
    except ImportError:
        b = _Bar(total, desc)
        return b.update_to, b.close
    t = tqdm(total=total, desc=desc, unit="pt", unit_scale=True)

    def update(done: int) -> None:
        t.update(min(done, total) - t.n)

    def close() -> None:
        t.update(total - t.n)
        t.close()

    return update, close
