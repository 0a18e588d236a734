"""grasp2f: exact grasp feasibility and load tolerance for two fingers on a cylinder.

The public API (everything else is private):

* problem: :class:`GraspProblem`, :class:`Hand`, :class:`Load`
* config: :func:`load_config` → :class:`Spec`, :func:`parse_config`
* answers: :func:`feasible_angles`, :func:`feasible_angles_many`,
  :func:`load_tolerance`, :func:`adaptive_tolerance`, :func:`evaluate`,
  :func:`squeeze_range`, :func:`squeeze_interval`, :func:`withstand`,
  :func:`optimize`, :func:`motion` (with :func:`read_trajectory`, :class:`Body`)
* quality: :func:`force_closure`, :func:`epsilon_l1`, :func:`disturbance_radius`
* building blocks: :func:`contact_forces`, :func:`inverse_kinematics`,
  :func:`joint_torques`, :func:`margin_model`, :class:`IntervalSet`

The config names are imported on first use, so that the numeric core can be
used (and the command line can prepare pydantic) without importing pydantic.
"""

__version__ = "0.1.0"

from .constraints import FAMILIES, Constraint, MarginModel, constraints_of, margin_model
from .contact import contact_forces, friction_angles, grasp_matrix, load_vector
from .errors import ConfigError, ConfigProblem, Grasp2fError, ModelError
from .evaluate import Evaluation, evaluate
from .feasible import FeasibleResult, feasible_angles, feasible_angles_many
from .intervals import Interval, IntervalSet
from .kinematics import InverseKinematics, forward_kinematics, inverse_kinematics, joint_torques
from .motion import Body, MotionBlock, MotionLoads, MotionResult, body_of, motion, motion_blocks, motion_loads
from .optimize import OptimizeResult, optimize
from .problem import NOMINAL_LOAD, GraspProblem, Hand, Load, as_problem
from .quality import GraspQuality, disturbance_radius, epsilon_l1, force_closure, grasp_quality
from .squeeze import SqueezeInterval, squeeze_interval, squeeze_range
from .tolerance import AdaptiveBand, LoadBand, ToleranceResult, adaptive_tolerance, load_envelope, load_tolerance
from .trajectory import Trajectory, iter_trajectory, read_trajectory, spool_trajectory
from .withstand import WithstandResult, withstand

_LAZY = {"Spec", "load_config", "parse_config"}

__all__ = [
    "__version__",
    "GraspProblem", "Hand", "Load", "NOMINAL_LOAD", "as_problem",
    "Spec", "load_config", "parse_config",
    "feasible_angles", "feasible_angles_many", "FeasibleResult",
    "load_tolerance", "ToleranceResult", "LoadBand", "adaptive_tolerance", "AdaptiveBand", "load_envelope",
    "evaluate", "Evaluation",
    "squeeze_range", "squeeze_interval", "SqueezeInterval",
    "withstand", "WithstandResult",
    "motion", "motion_blocks", "motion_loads", "body_of", "Body", "MotionLoads", "MotionBlock", "MotionResult",
    "Trajectory", "read_trajectory", "iter_trajectory", "spool_trajectory",
    "optimize", "OptimizeResult",
    "force_closure", "epsilon_l1", "disturbance_radius", "grasp_quality", "GraspQuality",
    "contact_forces", "friction_angles", "grasp_matrix", "load_vector",
    "inverse_kinematics", "InverseKinematics", "forward_kinematics", "joint_torques",
    "margin_model", "MarginModel", "constraints_of", "Constraint", "FAMILIES",
    "Interval", "IntervalSet",
    "Grasp2fError", "ModelError", "ConfigError", "ConfigProblem",
]


def __getattr__(name):
    if name in _LAZY:
        from . import config

        value = getattr(config, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'grasp2f' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
