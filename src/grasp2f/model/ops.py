"""The two arithmetics of the model: numpy arrays and Python floats.

Every formula of :mod:`grasp2f.model` is written once, against an ``ops``
object, and runs on arrays (``NUMPY_OPS``: whole batches of grasps) or on
Python floats (``MATH_OPS``: one grasp, no numpy overhead).  Both perform the
same operations in the same order, so they give the same bits.
"""

from __future__ import annotations

__all__ = ["NUMPY_OPS", "MATH_OPS"]

import math

import numpy as np


class _NumpyOps:
    """Array operations of the pose kernel (numpy; nan where a finger cannot reach)."""

    sqrt = staticmethod(np.sqrt)
    arccos = staticmethod(np.arccos)
    arctan2 = staticmethod(np.arctan2)
    maximum = staticmethod(np.maximum)
    minimum = staticmethod(np.minimum)
    abs = staticmethod(np.abs)
    where = staticmethod(np.where)
    logical_and = staticmethod(np.logical_and)

    clip = staticmethod(np.clip)

    @staticmethod
    def none_true(cond) -> bool:
        return not bool(np.any(cond))

    @staticmethod
    def nan_unless(ok, v):
        return np.where(ok, v, np.nan)


class _MathOps:
    """The same operations on Python floats (the scalar path: no numpy overhead)."""

    sqrt = staticmethod(lambda v: math.sqrt(v) if v >= 0 else math.nan)
    arccos = staticmethod(math.acos)
    arctan2 = staticmethod(math.atan2)
    maximum = staticmethod(lambda u, v: u if u >= v or u != u else v)  # nan from either, as np.maximum
    minimum = staticmethod(lambda u, v: u if u <= v or u != u else v)  # nan from either, as np.minimum
    abs = staticmethod(abs)
    where = staticmethod(lambda cond, u, v: u if cond else v)
    logical_and = staticmethod(lambda p, q: p and q)

    @staticmethod
    def none_true(cond) -> bool:
        return not cond

    @staticmethod
    def clip(v, lo, hi):
        return min(max(v, lo), hi)

    @staticmethod
    def nan_unless(ok, v):
        return v if ok else math.nan


NUMPY_OPS = _NumpyOps()
"""Operations of the model on arrays."""
MATH_OPS = _MathOps()
"""Operations of the model on Python floats."""
