"""The application layer: the command line and its renderers.

The numeric core (the flat modules of :mod:`grasp2f`) never imports this
package.
"""

from .commands import ExitCode, app, main

__all__ = ["ExitCode", "app", "main"]
