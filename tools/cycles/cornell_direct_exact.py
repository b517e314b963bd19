#!/usr/bin/env python3
"""Exact direct light (max_depth 2) on the back wall or the green wall of scenes/cornell_box.xml, an analytic
reference beside Cycles: the irradiance of a uniform polygonal light at a point is Lambert's
polygon formula, E = L/2 * sum_i angle(v_i, v_i+1) * (n . unit(v_i x v_i+1)) with v_i the light's
corners relative to the point, and the pixel value of a diffuse surface is reflectance/pi * E.
Averaged over a grid of points in each pixel (the box filter); the pixels of the rectangle must see
the whole light (checked against the two blocks on a grid of light points, else it refuses).

Usage: tools/cycles/cornell_direct_exact.py --res 128 [--wall back|green] [--rect 0.55 0.25 0.75 0.55]
                                           [--sub 4]
Prints the mean R G B over the rectangle (fractions of the picture, y from the top, the same
rounding as compare_cornell.sh)."""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "..", "scenes", "cornell_box")
LIGHT_RGB = (17.19855, 11.47072, 3.04396)  # as cornell_box.py: render's reading of the spectrum
# Per wall: reflectance, normal, and where the camera ray through image coordinates (u, v) meets
# it (the back wall is the plane z = 559.2, the green wall x = 0), with the wall's extent.
WALLS = {
    "back": ((0.725, 0.71, 0.68), (0.0, 0.0, -1.0)),
    "green": ((0.14, 0.45, 0.091), (1.0, 0.0, 0.0)),
}
ORIGIN = (278.0, 273.0, -800.0)
TAN_HALF = math.tan(math.radians(39.3077) / 2)


def wall_point(wall, u, v):
    # The camera ray is ORIGIN + t (-u, v, 1): image right is -x.
    if wall == "back":
        t = 559.2 - ORIGIN[2]
        p = (ORIGIN[0] - u * t, ORIGIN[1] + v * t, 559.2)
        return p if 0 < p[0] < 549.6 and 0 < p[1] < 548.8 else None
    if u <= 0:
        return None
    t = ORIGIN[0] / u
    p = (0.0, ORIGIN[1] + v * t, ORIGIN[2] + t)
    return p if 0 < p[1] < 548.8 and 0 < p[2] < 559.2 else None


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def norm(a): return math.sqrt(dot(a, a))


def read_obj(name):
    verts, faces = [], []
    with open(os.path.join(SCENE, name + ".obj")) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                faces.append([verts[int(x.split("/")[0]) - 1] for x in t[1:]])
    return verts, faces


def half_spaces(faces):
    # Outward-wound convex block: inside = behind every face plane (and above the floor).
    planes = []
    for f in faces:
        n = cross(sub(f[1], f[0]), sub(f[2], f[0]))
        planes.append((n, dot(n, f[0])))
    planes.append(((0.0, -1.0, 0.0), 0.0))
    return planes


def segment_hits(p, q, planes):
    # Clips the segment p->q against the half-spaces n.x <= d; hit if anything is left inside.
    t0, t1 = 1e-6, 1 - 1e-6
    d = sub(q, p)
    for n, c in planes:
        den = dot(n, d)
        num = c - dot(n, p)
        if abs(den) < 1e-12:
            if num < 0:
                return False
            continue
        t = num / den
        if den > 0:
            t1 = min(t1, t)
        else:
            t0 = max(t0, t)
        if t0 > t1:
            return False
    return True


def irradiance_factor(p, n, light):
    s = 0.0
    for i in range(len(light)):
        a, b = sub(light[i], p), sub(light[(i + 1) % len(light)], p)
        c = cross(a, b)
        angle = math.acos(max(-1.0, min(1.0, dot(a, b) / (norm(a) * norm(b)))))
        s += angle * dot(n, c) / norm(c)
    return abs(s) / 2


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--res", type=int, default=128)
    ap.add_argument("--wall", choices=sorted(WALLS), default="back")
    ap.add_argument("--rect", type=float, nargs=4, default=(0.55, 0.25, 0.75, 0.55))
    ap.add_argument("--sub", type=int, default=4)
    a = ap.parse_args()
    light = read_obj("light")[1][0]
    blockers = [half_spaces(read_obj(b)[1]) for b in ("short_block", "tall_block")]
    grid = [tuple(light[0][k] + u * (light[1][k] - light[0][k]) + v * (light[3][k] - light[0][k])
                  for k in range(3)) for u in [i / 8 for i in range(9)] for v in [j / 8 for j in range(9)]]
    x0, y0, x1, y1 = (int(f * a.res + 0.5) for f in a.rect)
    reflectance, normal = WALLS[a.wall]
    total, count = 0.0, 0
    for py in range(y0, y1):
        for px in range(x0, x1):
            for sy in range(a.sub):
                for sx in range(a.sub):
                    u = (2 * (px + (sx + 0.5) / a.sub) / a.res - 1) * TAN_HALF
                    v = (1 - 2 * (py + (sy + 0.5) / a.sub) / a.res) * TAN_HALF
                    p = wall_point(a.wall, u, v)
                    if p is None or any(segment_hits(ORIGIN, p, b) for b in blockers):
                        sys.exit("cornell_direct_exact.py: pixel (%d, %d) does not show the %s wall"
                                 % (px, py, a.wall))
                    for q in grid:
                        if any(segment_hits(p, q, b) for b in blockers):
                            sys.exit("cornell_direct_exact.py: pixel (%d, %d) is partly shadowed" % (px, py))
                    total += irradiance_factor(p, normal, light)
                    count += 1
    e = total / count
    print(" ".join("%.6g" % (w / math.pi * e * l) for w, l in zip(reflectance, LIGHT_RGB)))


main()
