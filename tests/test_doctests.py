"""The Examples sections of the headline functions run as doctests (from the repo root, as the suite does)."""

from __future__ import annotations

import doctest
import importlib

import pytest

import grasp2f

HEADLINE = [
    "feasible_angles", "feasible_angles_many", "load_tolerance", "adaptive_tolerance", "load_envelope",
    "withstand", "evaluate", "squeeze_interval", "squeeze_range", "optimize", "motion",
]


@pytest.mark.parametrize("name", HEADLINE)
def test_headline_function_has_a_running_example(name):
    func = getattr(grasp2f, name)
    assert func.__doc__ and ">>>" in func.__doc__, f"{name} has no Examples section"
    module = importlib.import_module(func.__module__)
    finder = doctest.DocTestFinder()
    tests = [t for t in finder.find(module) if t.name == f"{module.__name__}.{name}"]
    assert tests and tests[0].examples
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.failed == 0 and result.attempted > 0
