"""Progress bars: tqdm when it is installed (an optional dependency), nothing otherwise."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any


class _Silent:
    """What a progress bar offers, doing nothing."""

    def __init__(self, iterable: Iterable | None = None) -> None:
        self._iterable = iterable

    def __iter__(self):
        return iter(self._iterable if self._iterable is not None else ())

    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


def progress_bar(
    iterable: Iterable | None = None,
    *,
    desc: str,
    total: int | None = None,
    enabled: bool = True,
    unit: str = "it",
) -> Any:
    """A tqdm bar on stderr (hidden when stderr is no terminal), or a silent stand-in.

    Silent when ``enabled`` is false or tqdm is not installed; the stand-in iterates, updates
    and closes like a bar, so callers need not care which they got.
    """
    if not enabled:
        return _Silent(iterable)
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return _Silent(iterable)
    return tqdm(
        iterable, desc=desc, total=total, disable=None, leave=False, dynamic_ncols=True, unit=unit
    )
