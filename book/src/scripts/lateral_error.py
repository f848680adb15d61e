#!/usr/bin/env python3
"""RMS and max of the lateral error d of eq. (11) in a `ppfc simulate` run.

Usage: lateral_error.py OUT_DIR   (the --out directory: path.csv and log.csv)

For every logged cycle, d = |nu_k . (p - p_d,k)| with k the segment the
controller tracked, p the true nozzle position and nu_k = e_k x n_m,k the
normal of the plane Pi_k of eqs. (9)-(11), built as problems/ppfc-ocp/src/path.rs
builds it. The first second (the start from rest) is left out.
"""
import csv
import math
import sys


def sub(a, b): return [x - y for x, y in zip(a, b)]
def dot(a, b): return sum(x * y for x, y in zip(a, b))
def scale(a, s): return [x * s for x in a]
def norm(a): return math.sqrt(dot(a, a))
def unit(a): return scale(a, 1.0 / norm(a))
def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def rotate(axis, angle, v):  # Rodrigues
    c, s = math.cos(angle), math.sin(angle)
    return [v[i] * c + cross(axis, v)[i] * s + axis[i] * dot(axis, v) * (1 - c) for i in range(3)]


out = sys.argv[1]
with open(f"{out}/path.csv") as f:
    rows = [list(map(float, r)) for r in csv.reader(f) if r and r[0] != "x"]
points = [r[:3] for r in rows]
normals = [unit(r[3:]) for r in rows]
planes = []
for k in range(len(points) - 1):
    e = unit(sub(points[k + 1], points[k]))
    c = cross(normals[k], normals[k + 1])
    angle = math.atan2(norm(c), dot(normals[k], normals[k + 1]))
    axis = unit(c) if norm(c) > 1e-15 else unit(cross(normals[k], [1, 0, 0]))
    half = rotate(axis, angle / 2, normals[k])
    mid = unit(sub(half, scale(e, dot(e, half))))
    planes.append(cross(e, mid))

errors = []
with open(f"{out}/log.csv") as f:
    for r in csv.DictReader(f):
        if float(r["time_s"]) < 1.0:
            continue
        k = int(r["segment"])
        p = [float(r["true_x_m"]), float(r["true_y_m"]), float(r["true_z_m"])]
        errors.append(abs(dot(planes[k], sub(p, points[k]))))
rms = math.sqrt(sum(e * e for e in errors) / len(errors))
print(f"lateral error d (11): RMS {rms * 1e3:.3f} mm, max {max(errors) * 1e3:.3f} mm over {len(errors)} cycles")
