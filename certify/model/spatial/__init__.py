"""Spatial serial arms of revolute joints (DH tables; URDF next), behind the seam in progress:

    chain.py      a DH table's kinematics and its dynamics in regressor form (M, dM, Christoffel, G, dG)
    pinocchio.py  the same chain in Pinocchio, built from the table alone (the oracle of the tests)

Not yet a `certify.model.manipulator.Manipulator`: the spec does not read ``kind: dh`` yet and the interval
face is still to be written (issue 11).
"""
