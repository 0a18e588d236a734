"""grasp2f: exact grasp feasibility and load tolerance for two fingers on a cylinder.

The public API (everything else is private):

* problem: :class:`GraspProblem`, :class:`Hand`, :class:`Load`
* config: :func:`load_config` → :class:`Spec`, :func:`parse_config`
* answers: :func:`feasible_angles`, :func:`load_tolerance`, :func:`evaluate`
* building blocks: :func:`contact_forces`, :func:`inverse_kinematics`,
  :func:`joint_torques`, :func:`margin_model`, :class:`IntervalSet`
"""

__version__ = "0.1.0"

from .config import Spec, load_config, parse_config
from .constraints import FAMILIES, Constraint, MarginModel, constraints_of, margin_model
from .contact import contact_forces, friction_angles, grasp_matrix, load_vector
from .errors import ConfigError, ConfigProblem, Grasp2fError, ModelError
from .evaluate import Evaluation, evaluate
from .feasible import FeasibleResult, feasible_angles
from .intervals import Interval, IntervalSet
from .kinematics import InverseKinematics, forward_kinematics, inverse_kinematics, joint_torques
from .problem import NOMINAL_LOAD, GraspProblem, Hand, Load
from .tolerance import LoadBand, ToleranceResult, load_tolerance

__all__ = [
    "__version__",
    "GraspProblem", "Hand", "Load", "NOMINAL_LOAD",
    "Spec", "load_config", "parse_config",
    "feasible_angles", "FeasibleResult",
    "load_tolerance", "ToleranceResult", "LoadBand",
    "evaluate", "Evaluation",
    "contact_forces", "friction_angles", "grasp_matrix", "load_vector",
    "inverse_kinematics", "InverseKinematics", "forward_kinematics", "joint_torques",
    "margin_model", "MarginModel", "constraints_of", "Constraint", "FAMILIES",
    "Interval", "IntervalSet",
    "Grasp2fError", "ModelError", "ConfigError", "ConfigProblem",
]
