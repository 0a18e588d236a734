"""``python -m grasp2f``."""

from .cli import main

main()
