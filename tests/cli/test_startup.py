"""``imgnav`` starts fast: loading the commands imports none of their stacks (issue 22, item 6).

Every ``--help`` and ``--version`` loads all command modules; each command imports OpenCV, numpy,
networkx, h5py, mcap or scipy only when it runs. Timings: ``python benchmarks/run.py cli-startup``.
"""

from __future__ import annotations

import json
import subprocess
import sys

from cli_runner import imgnav
from imgnav_cli.drive import DEFAULT_MARKER
from imgnav_cli.options import Policy

from imgnav import __version__

HEAVY = ("cv2", "numpy", "networkx", "h5py", "mcap", "scipy")


def _modules_after(code: str) -> list[str]:
    """Top-level names of the modules a fresh interpreter holds after running ``code``."""
    script = f"{code}\nimport json, sys\nprint(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60, check=True)
    loaded: list[str] = json.loads(result.stdout.splitlines()[-1])
    return loaded


def test_loading_the_cli_imports_no_command_stack() -> None:
    loaded = _modules_after("import imgnav_cli.main")
    assert [name for name in HEAVY if name in loaded] == []


def test_the_check_sees_a_command_stack_when_one_is_imported() -> None:
    # the test above can fail: the same check finds the stack of a module that imports it
    loaded = _modules_after("import imgnav_cli.main\nimport imgnav.api.graph")
    assert {"cv2", "numpy", "networkx"} <= set(loaded)


def test_version_prints_the_version() -> None:
    result = imgnav("--version")
    assert result.returncode == 0, result.stderr
    assert result.stdout == f"imgnav {__version__}\n"


def test_help_lists_every_command() -> None:
    result = imgnav("--help")
    assert result.returncode == 0, result.stderr
    for command in ("segment", "horizons", "localise", "plan", "drive", "explore", "report", "session", "sim",
                    "graph", "eval"):  # fmt: skip
        assert f" {command} " in result.stdout


def test_the_cli_copies_of_library_choices_match_the_library() -> None:
    from imgnav.api.drive import DEFAULT_MARKER as LIBRARY_MARKER
    from imgnav.control.explore import ExplorePolicy

    assert [p.value for p in Policy] == [p.value for p in ExplorePolicy]
    assert DEFAULT_MARKER == LIBRARY_MARKER
