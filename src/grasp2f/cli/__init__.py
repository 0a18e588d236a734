"""The application layer: the command line (:mod:`.commands`) and its renderers.

The numeric core (the flat modules of :mod:`grasp2f`) never imports this
package.  Layout: :mod:`.app` (the typer application and its exit path),
:mod:`.exits` (exit codes and every stderr message),
:mod:`.streams` (stdout as a Unix tool uses it), :mod:`.runner` (the one body
every command runs through), :mod:`.commands`, and the renderers
:mod:`.render_json`, :mod:`.render_table`, :mod:`.plots`,
:mod:`.plots_motion`, :mod:`.report`, the table model
:mod:`.tables`, :mod:`.require_cmd` (`grasp2f require`) and :mod:`.fit_cmd` (`grasp2f fit`, drawn by
:mod:`.plots_fit`); :mod:`.sweep` streams grids of runs.
"""

import os

# pydantic scans every installed distribution for plugins on first use
# (~15 ms of start-up); grasp2f uses none.  Only the command-line process opts
# out, before anything imports pydantic; a library user's process is untouched.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
# One BLAS thread: grasp2f's arrays are small enough that a thread pool only costs
# start-up (tens of ms for OpenBLAS on a loaded machine).  Set before numpy is
# imported, and only where the user has not chosen a value.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

# after the environment above; registers the commands on app (`grasp2f require`, `grasp2f fit` in their own modules)
from . import commands, fit_cmd, require_cmd  # noqa: E402, F401
from .app import app, main  # noqa: E402
from .exits import ExitCode  # noqa: E402

__all__ = ["ExitCode", "app", "main"]
