"""``make bench``: every benchmark table; each row's ratio is against a baseline of the same run.

Sections: the session layer (``session_io.py``) and the simulator (``sim_render.py``).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import session_io
import sim_render


def main() -> None:
    print(f"{'benchmark':<28} {'variant':<36} {'value':>9} {'ratio':>7}")
    for section in (session_io, sim_render):
        for name, variant, value, ratio in section.rows():
            print(f"{name:<28} {variant:<36} {value:>9.4f} {ratio:>7.2f}", flush=True)


if __name__ == "__main__":
    main()
