"""The imgnav exception hierarchy and the exit codes the CLI maps it to.

::

    ImgnavError                      exit 1 unless a subclass says otherwise
    ├── InputError                   bad input a user can fix
    │   ├── SessionError             an MCAP session cannot be read or written as asked
    │   │   └── DamagedSessionError  the file is truncated or corrupt (exit 3, partial data)
    │   ├── CalibrationError         a camera calibration or robot profile is missing or wrong
    │   └── ConfigError              a params/config file or flag is wrong
    ├── ShapeError                   an array argument has the wrong shape or dtype
    ├── MappingError                 the map cannot be built or read
    ├── LocalisationError            a query cannot be localised
    ├── NoRouteError                 no path between two nodes
    └── DriverError                  the robot link failed
        ├── DriverTimeoutError
        └── LinkError

A user error is one line on stderr; anything that is not an ``ImgnavError`` is a bug.
"""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    """Documented process exit codes of the ``imgnav`` command."""

    OK = 0
    BAD_INPUT = 1  # an ImgnavError: the input or the request is wrong
    USAGE = 2  # bad command-line usage (typer's own code)
    PARTIAL = 3  # the job finished but data was lost or damaged
    NOT_REACHED = 4  # drive goto / home: the robot stopped short of the goal (servo or docking gave up)
    BUG = 70  # an unexpected exception (EX_SOFTWARE)
    INTERRUPTED = 130  # Ctrl-C


class ImgnavError(Exception):
    """Root of every error imgnav raises on purpose."""

    exit_code: ExitCode = ExitCode.BAD_INPUT


class InputError(ImgnavError):
    """Input a user can fix: a file, a topic, a flag."""


class SessionError(InputError):
    """An MCAP session cannot be read or written as asked."""


class DamagedSessionError(SessionError):
    """An MCAP session is truncated or corrupt; some data may be salvageable."""

    exit_code = ExitCode.PARTIAL


class CalibrationError(InputError):
    """A camera calibration or robot profile is missing, malformed or inconsistent."""


class ConfigError(InputError):
    """A params file or a command-line value is wrong."""


class ShapeError(ImgnavError, ValueError):
    """An array argument has the wrong shape or dtype."""


class MappingError(ImgnavError):
    """The topological map cannot be built, read or written."""


class LocalisationError(ImgnavError):
    """A query cannot be localised against the map."""


class NoRouteError(ImgnavError):
    """No route exists between the requested nodes."""


class DriverError(ImgnavError):
    """The link to the robot failed; the robot has been told to stop."""


class DriverTimeoutError(DriverError):
    """The robot did not answer in time."""


class LinkError(DriverError):
    """The serial link is closed, garbled or unreachable."""
