# Renders scenes/veach_mis.xml (with -D material=none) with Blender Cycles 3.4 (CPU, headless), with
# the settings of tools/cycles/cycles_common.py: four GGX plates under four spherical lights of
# equal power, a dim floor and back wall, a faint constant background.
#
#   blender -b --factory-startup --python tools/cycles/veach_mis.py -- \
#       --out cycles.exr --spp 1024 --res 128 --max-bounces 6 [--seed 0] [--threads 0]
#
# Mapping (Blender 3.4):
# - roughconductor material="none", GGX alpha a <-> Glossy BSDF, GGX, white, roughness sqrt(a)
#   (Cycles squares the roughness into alpha; neither has a Fresnel factor). Cycles' Glossy BSDF
#   has no conductor Fresnel, hence the scene's material=none for this pair.
# - rectangle ([-1, 1]^2 at z = 0, normal +z) and its <transform> <-> a quad with the same vertices.
# - sphere with an area emitter <-> an icosphere of 5 subdivisions (20 480 faces), smooth shaded,
#   emission of strength 1 (radiance): its facets lie within 2e-4 radii of the sphere, so its power
#   is the sphere's to 0.05%.
# - constant emitter <-> cycles_common.constant_world.
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_common as cc  # noqa: E402

# (scale x, y, rotation about x in degrees, translation y, z, GGX alpha), as in the XML.
PLATES = [
    (4.0, 0.7, -62.912, 1.55, -1.9, 0.005),
    (4.0, 0.7, -71.555, 0.75, 0.2, 0.02),
    (4.0, 0.7, -77.487, -0.05, 2.3, 0.07),
    (4.0, 0.7, -82.981, -0.85, 4.4, 0.2),
]
LIGHTS = [((-3.0, 5.0, -4.0), 0.03, 1800.0), ((-1.0, 5.0, -4.0), 0.1, 162.0),
          ((1.0, 5.0, -4.0), 0.3, 18.0), ((3.0, 5.0, -4.0), 0.9, 2.0)]
BACKGROUND = 0.01
DIM = (0.1, 0.1, 0.1)


def rectangle(name, to_world, material):
    corners = [Vector((-1, -1, 0)), Vector((1, -1, 0)), Vector((1, 1, 0)), Vector((-1, 1, 0))]
    return cc.add_mesh(name, [to_world @ c for c in corners], [(0, 1, 2, 3)], material)


def glossy(name, alpha):
    m, nodes, links, out = cc.new_material(name)
    bsdf = nodes.new("ShaderNodeBsdfGlossy")
    bsdf.distribution = "GGX"
    bsdf.inputs["Roughness"].default_value = math.sqrt(alpha)
    bsdf.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m


def emitter(name, radiance):
    m, nodes, links, out = cc.new_material(name)
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (radiance, radiance, radiance, 1.0)
    emission.inputs["Strength"].default_value = 1.0
    links.new(emission.outputs["Emission"], out.inputs["Surface"])
    m.cycles.sample_as_light = True
    return m


def build_scene(args):
    cc.clear_scene()
    for i, (sx, sy, angle, ty, tz, alpha) in enumerate(PLATES):
        to_world = (Matrix.Translation((0.0, ty, tz)) @ Matrix.Rotation(math.radians(angle), 4, "X")
                    @ Matrix.Diagonal((sx, sy, 1.0, 1.0)))
        rectangle("plate%d" % i, to_world, glossy("plate%d" % i, alpha))
    for i, (centre, radius, radiance) in enumerate(LIGHTS):
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=5, radius=radius, location=centre)
        obj = bpy.context.active_object
        obj.name = "light%d" % i
        bpy.ops.object.shade_smooth()
        obj.data.materials.clear()
        obj.data.materials.append(emitter("light%d" % i, radiance))
    dim = cc.diffuse_material("dim", DIM)[0]
    floor = (Matrix.Translation((0.0, -2.0, 0.0)) @ Matrix.Rotation(math.radians(-90.0), 4, "X")
             @ Matrix.Scale(30.0, 4))
    rectangle("floor", floor, dim)
    rectangle("back", Matrix.Translation((0.0, 0.0, -8.0)) @ Matrix.Scale(30.0, 4), dim)
    # <sensor>: lookat origin (0, 2.8, 14), target (0, 1, 0), up (0, 1, 0); fov 36 along x.
    cc.add_camera((0.0, 2.8, 14.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), 36.0, "x")
    cc.constant_world((BACKGROUND,) * 3)


def main():
    args = cc.parse_args("veach_mis.py", res=(128, 128), max_bounces=6)
    build_scene(args)
    cc.configure(args)
    print("veach_mis.py: %dx%d, %d spp, max_bounces %d (Mitsuba max_depth %d)"
          % (args.width, args.height, args.spp, args.max_bounces, args.max_bounces + 2))
    cc.render()


main()
