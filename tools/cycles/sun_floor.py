# Renders scenes/sun_floor.xml with Blender Cycles 3.4 (CPU, headless) as an independent reference
# for `render`: a directional sun over a diffuse floor with a cube, with the settings of
# tools/cycles/cycles_common.py.
#
#   blender -b --factory-startup --python tools/cycles/sun_floor.py -- \
#       --out cycles.exr --spp 1024 --res 160x96 --max-bounces 0 [--seed 0] [--threads 0]
#
# Mapping: Mitsuba's `directional` <-> a Sun lamp of angle 0 (cycles_common.add_sun).
# `rectangle` and `cube` <-> meshes with the same vertices (Mitsuba's coordinates, y up).
# Cycles' Diffuse BSDF of roughness 0 is Lambert's, like Mitsuba's `diffuse`.
import os
import sys

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_common as cc  # noqa: E402

IRRADIANCE = (4.0, 3.0, 2.0)
DIRECTION = Vector((-1.0, -2.0, -1.0)).normalized()
FLOOR_HALF = 20.0
FLOOR_RHO = (0.5, 0.5, 0.5)
CUBE_RHO = (0.7, 0.35, 0.2)
CUBE_MIN, CUBE_MAX = Vector((-0.5, 0.0, -0.5)), Vector((0.5, 1.0, 0.5))


def cube_mesh(lo, hi):
    v = [Vector((hi.x if i & 1 else lo.x, hi.y if i & 2 else lo.y, hi.z if i & 4 else lo.z))
         for i in range(8)]
    # Counter-clockwise seen from outside: normals point out.
    faces = [(0, 4, 6, 2), (1, 3, 7, 5),  # -x, +x
             (0, 1, 5, 4), (2, 6, 7, 3),  # -y, +y
             (0, 2, 3, 1), (4, 5, 7, 6)]  # -z, +z
    return v, faces


def build_scene(args):
    cc.clear_scene()
    h = FLOOR_HALF
    # The rectangle scaled by 20 and turned -90 degrees about x: y = 0, normal +y.
    floor = [(-h, 0, -h), (-h, 0, h), (h, 0, h), (h, 0, -h)]
    cc.add_mesh("floor", floor, [(0, 1, 2, 3)], cc.diffuse_material("floor", FLOOR_RHO)[0])
    v, f = cube_mesh(CUBE_MIN, CUBE_MAX)
    cc.add_mesh("cube", v, f, cc.diffuse_material("cube", CUBE_RHO)[0])

    cc.add_sun(DIRECTION, IRRADIANCE)

    # <sensor>: lookat origin (3, 5, -7), target (0, 0, 0.5), up (0, 1, 0); fov 45 along x.
    cc.add_camera((3.0, 5.0, -7.0), (0.0, 0.0, 0.5), (0.0, 1.0, 0.0), 45.0, "x")
    cc.black_world()


def main():
    args = cc.parse_args("sun_floor.py", res=(160, 96), max_bounces=6)
    build_scene(args)
    cc.configure(args)
    print("sun_floor.py: %dx%d, %d spp, max_bounces %d (Mitsuba max_depth %d)"
          % (args.width, args.height, args.spp, args.max_bounces, args.max_bounces + 2))
    cc.render()


main()
