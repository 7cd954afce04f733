"""Ground positions of the car-trailer's hitch and trailer axle (paper 000, eq. 6).

The one Python implementation of this geometry: launch_configs' bag analysis draws the trailer
path of a recorded run with it, trailer_description's viz_markers the live trailer path.
Frames and signs as in doc/interfaces.md: X along the road, Y to the left, yaw psi1 of the car,
hitch angle psi2 of the trailer relative to the car (trailer heading psi1 + psi2).
"""
import numpy as np


def hitch_and_axle(X, Y, psi1, psi2, b, l_c, l_2):
    """((hx, hy), (tx, ty)) [m]: the hitch I, b behind C1 along the car, and the trailer axle
    T, l_c + l_2 behind the hitch along the trailer. X, Y [m], psi1, psi2 [rad] are numbers or
    arrays (numpy broadcasting); b, l_c, l_2 [m] the geometry of the vehicle file."""
    X, Y, psi1, psi2 = (np.asarray(v, dtype=float) for v in (X, Y, psi1, psi2))
    hx = X - b * np.cos(psi1)
    hy = Y - b * np.sin(psi1)
    heading = psi1 + psi2
    tx = hx - (l_c + l_2) * np.cos(heading)
    ty = hy - (l_c + l_2) * np.sin(heading)
    return (hx, hy), (tx, ty)
