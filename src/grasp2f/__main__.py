"""``python -m grasp2f``."""

from ._entry import main

main()
