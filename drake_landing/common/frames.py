"""Frame conventions shared by the scene and the vision code.

Vehicle-like frames (the world W, the UAV body B, the gimbal G, the platform P) are
forward-left-up (FLU). Optical-like frames (the camera C, the cue Q) are right-down-forward
(RDF), OpenCV's camera convention, which Drake's RgbdSensor also uses.
"""

import numpy as np
from pydrake.math import RotationMatrix

# R_FLU_RDF: an RDF frame's axes expressed in an FLU frame that faces the same way
# (x_RDF = -y_FLU, y_RDF = -z_FLU, z_RDF = x_FLU).
R_FLU_RDF = RotationMatrix(np.array([[0.0, 0.0, 1.0],
                                     [-1.0, 0.0, 0.0],
                                     [0.0, -1.0, 0.0]]))
