"""imgnav: image-based mobile-robot navigation from a monocular pan-tilt camera and odometry."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("imgnav")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
