"""Unit constants: the library works in SI; multiply a value given in a unit by its constant."""

import math

CM = 0.01
"""One centimetre in metres (the paper gives lengths, speeds and F2's distance in cm)."""

DEG = math.pi / 180.0
"""One degree in radians (the paper gives fields of view in degrees)."""
