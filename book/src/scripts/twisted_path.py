#!/usr/bin/env python3
"""A straight 50 mm path whose normals twist by 0.3 rad about the path direction.

Writes x,y,z,nx,ny,nz (m, robot base frame) to stdout, one point every 0.25 mm.
The line runs along +y at x = 0.45 m, z = 0.28 m, about 40 mm above the
simulated forearm (within the distance sensor's 50 mm range, so the run's
layer-height statistics exist; twisted.toml sets the external controller's
gain to 0, so the run measures the PPFC alone).
"""
import math
import sys

length, twist, spacing = 0.050, 0.30, 0.25e-3
count = round(length / spacing) + 1
print("x,y,z,nx,ny,nz")
for k in range(count):
    s = k * spacing
    theta = twist * s / length  # rotation about +y, the path direction
    # R_y(theta) applied to the downward normal (0, 0, -1)
    nx, ny, nz = -math.sin(theta), 0.0, -math.cos(theta)
    print(f"0.45,{s - length / 2:.6f},0.28,{nx:.12f},{ny:.1f},{nz:.12f}")
