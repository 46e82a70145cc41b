"""Progress bars for long jobs: on stderr, and silent when stderr is not a terminal.

tqdm is imported when a bar starts, so that ``imgnav --help`` does not pay for it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager


@contextmanager
def progress_bar(desc: str, unit: str = "B") -> Iterator[Callable[[int, int], None]]:
    """Yield an ``on_progress(done, total)`` callback that drives a tqdm bar.

    Args:
        desc: what is being done ("check", "import", ...).
        unit: "B" for bytes (scaled to kB/MB), else a counted thing ("frame").
    """
    from tqdm import tqdm

    scaled = unit == "B"
    with tqdm(desc=desc, unit=unit, unit_scale=scaled, unit_divisor=1024, disable=None, leave=False) as bar:

        def update(done: int, total: int) -> None:
            if bar.total != total:
                bar.total = total
            bar.update(done - bar.n)

        yield update


@contextmanager
def frame_counter(desc: str) -> Iterator[Callable[[str], None]]:
    """Yield an ``on_frame(frame_id)`` callback that counts frames on a tqdm bar of unknown length."""
    from tqdm import tqdm

    with tqdm(desc=desc, unit="frame", disable=None, leave=False) as bar:

        def tick(_frame_id: str) -> None:
            bar.update(1)

        yield tick
