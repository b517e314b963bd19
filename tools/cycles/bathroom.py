# Renders scenes/bathroom.xml (with -D counter=plain) with Blender Cycles 3.4 (CPU, headless), with
# the settings of tools/cycles/cycles_common.py: a room lit through a window by a bright panel, the
# sky (an environment map) and the sun.
#
#   blender -b --factory-startup --python tools/cycles/bathroom.py -- \
#       --out cycles.exr --spp 1024 --res 128x96 --max-bounces 6 [--radiance 30] [--seed 0]
#
# Mapping (Blender 3.4):
# - rectangle ([-1, 1]^2 at z = 0, normal +z, uv (x + 1) / 2, (y + 1) / 2) and cube ([-1, 1]^3)
#   with their <transform> <-> meshes with the same vertices and uvs.
# - diffuse <-> Diffuse BSDF of roughness 0 (Lambert); the floor's checkerboard (Mitsuba 3's:
#   colour0 where frac(u) > 1/2 and frac(v) > 1/2 agree, after its to_uv scale) <-> math nodes on
#   the uv computing the same.
# - the counter top: -D counter=plain's diffuse of 0.7 in both (Cycles has no marble texture).
# - area emitter (the window panel) <-> Emission of strength 1 times (1 - Backfacing) over a black
#   diffuse: Mitsuba's area light emits from its front side only.
# - envmap <-> cycles_common.envmap_world; directional <-> cycles_common.add_sun.
# - conductor material="none" (the mirror) <-> Glossy BSDF, Sharp, white.
# - dielectric bk7 / air <-> Glass BSDF, Sharp, IOR 1.5046 / 1.000277; the sphere <-> an
#   icosphere of 7 subdivisions, smooth shaded (as tools/cycles/env_spheres.py).
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_common as cc  # noqa: E402

SCENES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenes")
SKY = os.path.join(SCENES, "textures", "clear_sky.exr")
WALL = (0.78, 0.76, 0.72)
GLASS_IOR = 1.5046 / 1.000277


def placed(scale, rotation=None, translation=(0.0, 0.0, 0.0)):
    """Mitsuba's <transform>: <scale>, then <rotate axis angle>, then <translate>."""
    m = Matrix.Diagonal((*scale, 1.0))
    if rotation:
        axis, angle = rotation
        m = Matrix.Rotation(math.radians(angle), 4, axis) @ m
    return Matrix.Translation(translation) @ m


def mesh_with_uvs(name, vertices, uvs, faces, material, to_world):
    obj = cc.add_mesh(name, [to_world @ Vector(v) for v in vertices], faces, material)
    layer = obj.data.uv_layers.new(name="uv")
    for poly in obj.data.polygons:
        for loop in poly.loop_indices:
            layer.data[loop].uv = uvs[obj.data.loops[loop].vertex_index]
    return obj


def rectangle(name, material, to_world):
    corners = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    uvs = [(0, 0), (1, 0), (1, 1), (0, 1)]
    return mesh_with_uvs(name, corners, uvs, [(0, 1, 2, 3)], material, to_world)


def cube(name, material, to_world):
    vertices, uvs, faces = [], [], []
    for axis in range(3):
        for side in (-1, 1):
            n = [0, 0, 0]
            n[axis] = side
            a, b = [0, 0, 0], [0, 0, 0]
            a[(axis + 1) % 3] = 1
            b[(axis + 2) % 3] = 1
            if side < 0:
                a, b = b, a
            base = len(vertices)
            for cx, cy in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                vertices.append(tuple(n[i] + a[i] * cx + b[i] * cy for i in range(3)))
                uvs.append(((cx + 1) / 2, (cy + 1) / 2))
            faces.append((base, base + 1, base + 2, base + 3))
    return mesh_with_uvs(name, vertices, uvs, faces, material, to_world)


def checkerboard(name, color0, color1, scale_u, scale_v):
    m, nodes, links, bsdf, out = cc.diffuse_material(name, color0)
    uv = nodes.new("ShaderNodeUVMap")
    uv.uv_map = "uv"
    xyz = nodes.new("ShaderNodeSeparateXYZ")
    links.new(uv.outputs["UV"], xyz.inputs[0])

    def math_node(op, a, b=None):
        n = nodes.new("ShaderNodeMath")
        n.operation = op
        for i, x in enumerate((a, b)):
            if x is None:
                continue
            if isinstance(x, (int, float)):
                n.inputs[i].default_value = float(x)
            else:
                links.new(x, n.inputs[i])
        return n.outputs["Value"]

    def upper_half(coordinate, scale):
        return math_node("GREATER_THAN", math_node("FRACT", math_node("MULTIPLY", coordinate, scale)),
                         0.5)

    differ = math_node("ABSOLUTE", math_node("SUBTRACT", upper_half(xyz.outputs["X"], scale_u),
                                             upper_half(xyz.outputs["Y"], scale_v)))
    mix = nodes.new("ShaderNodeMixRGB")
    mix.blend_type = "MIX"
    links.new(differ, mix.inputs["Fac"])
    mix.inputs["Color1"].default_value = (*color0, 1.0)
    mix.inputs["Color2"].default_value = (*color1, 1.0)
    links.new(mix.outputs["Color"], bsdf.inputs["Color"])
    return m


def window_light(radiance):
    return cc.front_emission_material("window", (0.0, 0.0, 0.0), (radiance,) * 3)


def node_material(name, kind, **inputs):
    m, nodes, links, out = cc.new_material(name)
    bsdf = nodes.new(kind)
    for key, value in inputs.items():
        if key == "distribution":
            bsdf.distribution = value
        else:
            bsdf.inputs[key].default_value = value
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m


def build_scene(args):
    cc.clear_scene()
    wall = cc.diffuse_material("wall", WALL)[0]
    floor = checkerboard("floor", (0.75, 0.75, 0.72), (0.12, 0.16, 0.22), 6.0, 8.0)
    rectangle("floor", floor, placed((1.5, 2, 1), ("X", -90)))
    rectangle("ceiling", wall, placed((1.5, 2, 1), ("X", 90), (0, 2.5, 0)))
    rectangle("back", wall, placed((1.5, 1.25, 1), None, (0, 1.25, -2)))
    rectangle("front", wall, placed((1.5, 1.25, 1), ("Y", 180), (0, 1.25, 2)))
    rectangle("right", wall, placed((2, 1.25, 1), ("Y", -90), (1.5, 1.25, 0)))
    # The left wall around the window opening.
    rectangle("left_low", wall, placed((2, 0.5, 1), ("Y", 90), (-1.5, 0.5, 0)))
    rectangle("left_high", wall, placed((2, 0.25, 1), ("Y", 90), (-1.5, 2.25, 0)))
    rectangle("left_back", wall, placed((0.35, 0.5, 1), ("Y", 90), (-1.5, 1.5, -1.65)))
    rectangle("left_front", wall, placed((1.05, 0.5, 1), ("Y", 90), (-1.5, 1.5, 0.95)))
    rectangle("window_light", window_light(args.radiance),
              placed((0.9, 0.8, 1), ("Y", 90), (-2.3, 1.1, -0.7)))
    cc.envmap_world(SKY, 1.0)
    cc.add_sun((0.6, -0.75, -0.15), (20.0, 19.0, 17.0))
    mirror = node_material("mirror", "ShaderNodeBsdfGlossy", distribution="SHARP",
                           Color=(1.0, 1.0, 1.0, 1.0))
    rectangle("mirror", mirror, placed((0.5, 0.45, 1), None, (0.75, 1.55, -1.99)))
    counter = cc.diffuse_material("counter", (0.7, 0.7, 0.7))[0]
    cube("counter", counter, placed((0.7, 0.05, 0.3), None, (0.8, 0.85, -1.7)))
    cabinet = cc.diffuse_material("cabinet", (0.35, 0.22, 0.12))[0]
    cube("cabinet", cabinet, placed((0.65, 0.4, 0.27), None, (0.8, 0.4, -1.72)))
    glass = node_material("glass", "ShaderNodeBsdfGlass", distribution="SHARP", IOR=GLASS_IOR,
                          Color=(1.0, 1.0, 1.0, 1.0))
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=7, radius=0.15, location=(0.5, 1.05, -1.58))
    ball = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    ball.data.materials.clear()
    ball.data.materials.append(glass)
    # <sensor>: lookat origin (1.05, 1.55, 1.85), target (-0.25, 1.05, -1.6), up (0, 1, 0); fov 62
    # along x.
    cc.add_camera((1.05, 1.55, 1.85), (-0.25, 1.05, -1.6), (0.0, 1.0, 0.0), 62.0, "x")


def main():
    def extra(p):
        p.add_argument("--radiance", type=float, default=30.0, help="the window panel's radiance")

    args = cc.parse_args("bathroom.py", res=(128, 96), max_bounces=6, extra=extra)
    build_scene(args)
    cc.configure(args)
    print("bathroom.py: %dx%d, %d spp, max_bounces %d (Mitsuba max_depth %d), window radiance %g"
          % (args.width, args.height, args.spp, args.max_bounces, args.max_bounces + 2,
             args.radiance))
    cc.render()


main()
