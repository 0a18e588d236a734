"""The names the command line, the config and the core share, in one dependency-free place.

(Importing :mod:`grasp2f.cli.plots` pulls in matplotlib and :mod:`grasp2f.optimize`
numpy; the config and the CLI's help need only these names.)
"""

from __future__ import annotations

__all__ = ["PLOT_KINDS", "OPTIMIZE_INDICES", "SWEEP_COMMANDS", "completer", "zeta_names"]

PLOT_KINDS = ("friction", "normal", "torque", "alpha", "force", "moment", "grasp", "envelope", "quality", "motion")
"""Every figure ``grasp2f plot`` draws (:func:`grasp2f.cli.plots.make_figure`)."""

OPTIMIZE_INDICES = ("disturbance_radius", "epsilon_l1", "alpha_band", "force_band", "moment_band", "epsilon_linf",
                    "gws_volume", "min_singular", "grasp_isotropy")
"""The quality indices :func:`grasp2f.optimize` maximises (its search table has one entry each)."""

SWEEP_COMMANDS = ("evaluate", "squeeze", "tolerance", "feasible")
"""The commands ``grasp2f sweep --command`` runs per grid point."""


def completer(words):
    """Shell completion of one of ``words`` (typer's ``autocompletion=``): those that start as typed."""
    def complete(incomplete: str):
        return [w for w in words if w.startswith(incomplete)]

    return complete


def zeta_names(joints) -> list[str]:
    """The subscripts of the links' angles ζ, one per joint: the joints of its finger up to that one.

    (1, 2, 4, 5) → "1", "12", "4", "45" (the thesis's ζ1, ζ12, ζ4, ζ45, Eqs. 3.144–3.147); a three-link
    finger adds "123" ("456").
    """
    out, run = [], ""
    for j in joints:
        run = str(j) if j in (1, 4) else run + str(j)  # each finger's base joint (1, 4) starts its own
        out.append(run)
    return out
