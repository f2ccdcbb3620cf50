"""The thinning simulator from Python."""

from thinning._thinning import __version__

__all__ = ["__version__"]
