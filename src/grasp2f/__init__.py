"""grasp2f: exact grasp feasibility and load tolerance for two fingers on a cylinder.

The public API (everything else is private):

* problem: :class:`GraspProblem`, :class:`Hand`, :class:`Load`
* config: :func:`load_config` → :class:`Spec`, :func:`parse_config`
* answers: :func:`feasible_angles`, :func:`feasible_angles_many`,
  :func:`load_tolerance`, :func:`adaptive_tolerance`, :func:`evaluate`,
  :func:`squeeze_range`, :func:`squeeze_interval`, :func:`squeeze_function`, :func:`withstand`,
  :func:`require`, :func:`require_box`,
  :func:`optimize`, :func:`motion` (with :func:`read_trajectory`, :class:`Body`),
  :func:`fit_sizes` (with :func:`size_verdict`, :func:`problem_at_size`)
* quality: :func:`force_closure`, :func:`epsilon_l1`, :func:`disturbance_radius`,
  :func:`epsilon_linf`, :func:`gws_volume`, :func:`min_singular`, :func:`grasp_isotropy`,
  :func:`least_friction_closure`
* building blocks: :func:`contact_forces`, :func:`inverse_kinematics`,
  :func:`joint_torques`, :func:`margin_model`, :class:`IntervalSet`

Every name is imported from its module on first use (PEP 562), so
``import grasp2f`` is cheap and a command imports only the modules it runs
(the command line's start-up, issue 14); ``from grasp2f import evaluate``
works as usual.
"""

from __future__ import annotations

import sys
import types
from typing import TYPE_CHECKING

__version__ = "0.1.0"

_WHERE = {
    "constraints": ("FAMILIES", "Constraint", "MarginModel", "constraints_of", "margin_model"),
    "model.grasp": ("contact_forces", "friction_angles", "grasp_matrix", "load_vector"),
    "errors": ("ConfigError", "ConfigProblem", "Grasp2fError", "ModelError"),
    "evaluate": ("Evaluation", "evaluate"),
    "feasible": ("FeasibleResult", "feasible_angles", "feasible_angles_many"),
    "fit": ("FitEnd", "FitGrasp", "FitInterval", "FitResult", "SizeVerdict", "fit_sizes", "problem_at_size",
            "size_verdict"),
    "intervals": ("Interval", "IntervalSet"),
    "model.kinematics": ("InverseKinematics", "forward_kinematics", "inverse_kinematics", "joint_torques"),
    "motion": ("Body", "MotionBlock", "MotionLoads", "MotionResult", "body_of", "motion", "motion_blocks",
               "motion_loads"),
    "optimize": ("OptimizeResult", "optimize"),
    "problem": ("NOMINAL_LOAD", "GraspProblem", "Load", "as_problem"),
    "model.hand": ("Hand",),
    "quality": ("GraspQuality", "disturbance_radius", "epsilon_l1", "epsilon_linf", "force_closure", "grasp_isotropy",
                "grasp_quality", "gws_volume", "least_friction_closure", "min_singular"),
    "require": ("LeastLimit", "RequireResult", "Requirement", "require", "require_box"),
    "squeeze": ("SqueezeInterval", "squeeze_function", "squeeze_interval", "squeeze_range"),
    "tolerance": ("AdaptiveBand", "LoadBand", "ToleranceResult", "adaptive_tolerance", "load_envelope",
                  "load_tolerance", "load_tolerances"),
    "trajectory": ("Trajectory", "iter_trajectory", "read_trajectory", "spool_trajectory"),
    "withstand": ("WithstandResult", "withstand"),
    "config": ("Spec", "load_config", "parse_config"),
}
_MODULE_OF = {name: mod for mod, names in _WHERE.items() for name in names}

__all__ = [
    "__version__",
    "GraspProblem", "Hand", "Load", "NOMINAL_LOAD", "as_problem",
    "Spec", "load_config", "parse_config",
    "feasible_angles", "feasible_angles_many", "FeasibleResult",
    "load_tolerance", "load_tolerances", "ToleranceResult", "LoadBand", "adaptive_tolerance", "AdaptiveBand",
    "load_envelope",
    "evaluate", "Evaluation",
    "squeeze_range", "squeeze_interval", "squeeze_function", "SqueezeInterval",
    "withstand", "WithstandResult",
    "require", "require_box", "RequireResult", "Requirement", "LeastLimit",
    "fit_sizes", "size_verdict", "problem_at_size", "FitResult", "FitInterval", "FitEnd", "FitGrasp", "SizeVerdict",
    "motion", "motion_blocks", "motion_loads", "body_of", "Body", "MotionLoads", "MotionBlock", "MotionResult",
    "Trajectory", "read_trajectory", "iter_trajectory", "spool_trajectory",
    "optimize", "OptimizeResult",
    "force_closure", "epsilon_l1", "disturbance_radius", "grasp_quality", "GraspQuality",
    "epsilon_linf", "gws_volume", "min_singular", "grasp_isotropy", "least_friction_closure",
    "contact_forces", "friction_angles", "grasp_matrix", "load_vector",
    "inverse_kinematics", "InverseKinematics", "forward_kinematics", "joint_torques",
    "margin_model", "MarginModel", "constraints_of", "Constraint", "FAMILIES",
    "Interval", "IntervalSet",
    "Grasp2fError", "ModelError", "ConfigError", "ConfigProblem",
]


def __getattr__(name: str):
    mod = _MODULE_OF.get(name)
    if mod is None:
        raise AttributeError(f"module 'grasp2f' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{mod}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)


class _Package(types.ModuleType):
    """``grasp2f`` itself: a function named like its module stays the function.

    Importing the submodule ``grasp2f.evaluate`` makes the import system bind
    ``grasp2f.evaluate`` to the module; for ``evaluate``, ``motion``,
    ``optimize`` and ``withstand`` the public name is the function (as with
    eager ``from .evaluate import evaluate``), so that binding stores the function.
    """

    def __setattr__(self, name, value):
        if isinstance(value, types.ModuleType) and _MODULE_OF.get(name) == name:
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


if TYPE_CHECKING:  # static checkers see the eager imports
    from .config import Spec, load_config, parse_config
    from .constraints import FAMILIES, Constraint, MarginModel, constraints_of, margin_model
    from .errors import ConfigError, ConfigProblem, Grasp2fError, ModelError
    from .evaluate import Evaluation, evaluate
    from .feasible import FeasibleResult, feasible_angles, feasible_angles_many
    from .fit import FitEnd, FitGrasp, FitInterval, FitResult, SizeVerdict, fit_sizes, problem_at_size, size_verdict
    from .intervals import Interval, IntervalSet
    from .model.grasp import contact_forces, friction_angles, grasp_matrix, load_vector
    from .model.hand import Hand
    from .model.kinematics import InverseKinematics, forward_kinematics, inverse_kinematics, joint_torques
    from .motion import Body, MotionBlock, MotionLoads, MotionResult, body_of, motion, motion_blocks, motion_loads
    from .optimize import OptimizeResult, optimize
    from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem
    from .quality import (
        GraspQuality,
        disturbance_radius,
        epsilon_l1,
        epsilon_linf,
        force_closure,
        grasp_isotropy,
        grasp_quality,
        gws_volume,
        least_friction_closure,
        min_singular,
    )
    from .require import LeastLimit, Requirement, RequireResult, require, require_box
    from .squeeze import SqueezeInterval, squeeze_function, squeeze_interval, squeeze_range
    from .tolerance import (
        AdaptiveBand,
        LoadBand,
        ToleranceResult,
        adaptive_tolerance,
        load_envelope,
        load_tolerance,
        load_tolerances,
    )
    from .trajectory import Trajectory, iter_trajectory, read_trajectory, spool_trajectory
    from .withstand import WithstandResult, withstand
