"""grasp2f: exact grasp feasibility and load tolerance for two fingers on a cylinder.

The public API (everything else is private); names are imported on first use,
so ``import grasp2f`` is cheap:

* problem: :class:`GraspProblem`, :class:`Hand`, :class:`Load`
* config: :func:`load_config` → :class:`Spec`, :func:`parse_config`
* answers: :func:`feasible_angles`, :func:`load_tolerance`,
  :func:`adaptive_tolerance`, :func:`evaluate`, :func:`squeeze_range`,
  :func:`squeeze_interval`, :func:`withstand`, :func:`optimize`
* quality: :func:`force_closure`, :func:`epsilon_l1`, :func:`disturbance_radius`
* building blocks: :func:`contact_forces`, :func:`inverse_kinematics`,
  :func:`joint_torques`, :func:`margin_model`, :class:`IntervalSet`
"""

__version__ = "0.1.0"

_EXPORTS = {
    "config": ["Spec", "load_config", "parse_config"],
    "constraints": ["FAMILIES", "Constraint", "MarginModel", "constraints_of", "margin_model"],
    "contact": ["contact_forces", "friction_angles", "grasp_matrix", "load_vector"],
    "errors": ["ConfigError", "ConfigProblem", "Grasp2fError", "ModelError"],
    "evaluate": ["Evaluation", "evaluate"],
    "feasible": ["FeasibleResult", "feasible_angles", "feasible_angles_many"],
    "intervals": ["Interval", "IntervalSet"],
    "kinematics": ["InverseKinematics", "forward_kinematics", "inverse_kinematics", "joint_torques"],
    "problem": ["NOMINAL_LOAD", "GraspProblem", "Hand", "Load", "as_problem"],
    "tolerance": ["LoadBand", "ToleranceResult", "load_tolerance", "AdaptiveBand", "adaptive_tolerance"],
    "squeeze": ["SqueezeInterval", "squeeze_interval", "squeeze_range"],
    "withstand": ["WithstandResult", "withstand"],
    "quality": ["force_closure", "epsilon_l1", "disturbance_radius"],
    "optimize": ["OptimizeResult", "optimize"],
}
_WHERE = {name: mod for mod, names in _EXPORTS.items() for name in names}

__all__ = ["__version__", *_WHERE]


def __getattr__(name):
    mod = _WHERE.get(name)
    if mod is None:
        raise AttributeError(f"module 'grasp2f' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"grasp2f.{mod}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
