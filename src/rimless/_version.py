"""The package version, read from the installed metadata: its one source is pyproject.toml."""

from importlib import metadata

__all__ = ["__version__"]

try:
    __version__ = metadata.version("rimless")
except metadata.PackageNotFoundError:
    # A source tree put on sys.path without being installed has no metadata to read.
    __version__ = "0+unknown"
