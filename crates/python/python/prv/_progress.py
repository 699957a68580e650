"""The optional tqdm progress bar of the long computations (``progress=True``)."""

from __future__ import annotations

from types import TracebackType
from typing import Any, Callable, Optional, Type


class Bar:
    """A context manager giving the callback ``(done, total)`` that the native module calls from
    the calling thread; with ``show`` and tqdm installed it draws a tqdm bar, otherwise it does
    nothing."""

    def __init__(self, show: bool, label: str) -> None:
        self._bar: Any = None
        if show:
            try:
                from tqdm.auto import tqdm  # type: ignore[import-untyped,unused-ignore]
            except ImportError:  # tqdm is optional: no bar without it
                return
            self._bar = tqdm(total=0, desc=label)

    def callback(self) -> Optional[Callable[[int, int], None]]:
        """The callback for the native module, or ``None`` without a bar."""
        if self._bar is None:
            return None
        bar = self._bar

        def update(done: int, total: int) -> None:
            if bar.total != total:
                bar.total = total
            bar.n = done
            bar.refresh()

        return update

    def __enter__(self) -> "Bar":
        return self

    def __exit__(
        self,
        kind: Optional[Type[BaseException]],
        value: Optional[BaseException],
        trace: Optional[TracebackType],
    ) -> None:
        if self._bar is not None:
            self._bar.close()
