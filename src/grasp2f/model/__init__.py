"""The model of a two-fingered planar grasp: the physics, written once.

A static description plus free functions, in the spirit of pinocchio's
``Model`` and algorithms:

* :mod:`~grasp2f.model.shape` — the object: where grasp angle θ puts the
  contacts, and what a link must stay outside of (today: :class:`~grasp2f.model.shape.Circle`);
* :mod:`~grasp2f.model.finger` — a finger: place its tip at a contact (joint
  angles, link points, reach margins), the joint torques of a tip force;
* :mod:`~grasp2f.model.hand` — the hand: palm, two fingers, where the object
  sits (:class:`~grasp2f.model.hand.Hand`);
* :mod:`~grasp2f.model.grasp` — the grasp family θ ↦ the two contacts, their
  frames, and the contact forces that hold a load (Eq. 3.39);
* :mod:`~grasp2f.model.kinematics` — both fingers at their contacts, the
  inverse and forward kinematics and the joint torques as arrays;
* :mod:`~grasp2f.model.clearance` — the links clear of the object, the palm
  and each other;
* :mod:`~grasp2f.model.distance` — distances between points and segments, the
  cores of link capsules and fingertip discs;
* :mod:`~grasp2f.model.rows` — every constraint as a named row, and
  :func:`~grasp2f.model.rows.row_values`, the one formula every answer uses;
* :mod:`~grasp2f.model.ops` — the two arithmetics (numpy arrays, Python
  floats) the formulas run on, bit for bit alike.

Nothing outside this package computes a contact point, a joint angle, a
torque or a margin.
"""
