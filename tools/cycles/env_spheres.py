# Renders scenes/env_spheres.xml with Blender Cycles 3.4 (CPU, headless) as an independent reference
# for `render`: a smooth glass, a GGX-rough glass and a GGX-rough mirror sphere under the scene's
# environment map, with the settings of tools/cycles/cycles_common.py.
#
#   blender -b --factory-startup --python tools/cycles/env_spheres.py -- \
#       --out cycles.exr --spp 1024 --res 160x96 --max-bounces 10 [--seed 0] [--threads 0]
#       [--camera-only] [--env FILE] [--alpha 0.2]
#
# Mapping of the models (Blender 3.4):
# - dielectric (int_ior 1.5, ext_ior 1)  <-> Glass BSDF, Sharp, IOR 1.5.
# - roughdielectric GGX alpha a           <-> Glass BSDF, GGX (not Multiscatter GGX), roughness sqrt(a):
#   Cycles squares the node's roughness into the microfacet alpha.
# - roughconductor material="none" GGX a  <-> Glossy BSDF, GGX, white, roughness sqrt(a) (no Fresnel
#   factor in either: "none" is a perfect reflector).
# - sphere (analytic)                     <-> an icosphere of 7 subdivisions (327 680 faces), smooth
#   shaded: its facets lie within 1e-5 radii of the sphere.
# - envmap                                <-> the world, see cycles_common.envmap_world().
# --camera-only replaces the spheres by Holdout (black, as our max_depth 1 renders them): the
# background seen directly, to check the map's orientation and texel placement pixel by pixel.
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_common as cc  # noqa: E402

SCENES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenes")
ENV_MAP = os.path.join(SCENES, "textures", "env_spheres_sky.exr")
IOR = 1.5
SPHERES = [  # (centre, kind), radius 1
    ((2.2, 0.0, 0.0), "glass"),
    ((0.0, 0.0, 0.0), "rough_glass"),
    ((-2.2, 0.0, 0.0), "rough_mirror"),
]


def sphere_material(kind, camera_only, alpha):
    m, nodes, links, out = cc.new_material(kind)
    if camera_only:
        bsdf = nodes.new("ShaderNodeHoldout")
        links.new(bsdf.outputs["Holdout"], out.inputs["Surface"])
        return m
    if kind == "rough_mirror":
        bsdf = nodes.new("ShaderNodeBsdfGlossy")
        bsdf.distribution = "GGX"
        bsdf.inputs["Roughness"].default_value = math.sqrt(alpha)
    else:
        bsdf = nodes.new("ShaderNodeBsdfGlass")
        bsdf.distribution = "SHARP" if kind == "glass" else "GGX"
        bsdf.inputs["Roughness"].default_value = 0.0 if kind == "glass" else math.sqrt(alpha)
        bsdf.inputs["IOR"].default_value = IOR
    bsdf.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m


def build_scene(args):
    cc.clear_scene()
    for centre, kind in SPHERES:
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=7, radius=1.0, location=centre)
        obj = bpy.context.active_object
        obj.name = kind
        bpy.ops.object.shade_smooth()
        obj.data.materials.clear()
        obj.data.materials.append(sphere_material(kind, args.camera_only, args.alpha))
    # <sensor>: lookat origin (0, 0.5, -7), target (0, 0, 0), up (0, 1, 0); fov 55 along x.
    cc.add_camera((0.0, 0.5, -7.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 55.0, "x")
    cc.envmap_world(os.path.abspath(args.env) if args.env else ENV_MAP)


def main():
    def extra(p):
        p.add_argument("--camera-only", action="store_true",
                       help="spheres as Holdout: the map seen directly")
        p.add_argument("--alpha", type=float, default=0.2, help="GGX alpha of both rough spheres")
        p.add_argument("--env", help="another lat-long EXR instead of the scene's map "
                                     "(e.g. a constant one: a furnace)")

    args = cc.parse_args("env_spheres.py", res=(160, 96), max_bounces=10, extra=extra)
    build_scene(args)
    cc.configure(args)
    print("env_spheres.py: %dx%d, %d spp, max_bounces %d (Mitsuba max_depth %d)%s"
          % (args.width, args.height, args.spp, args.max_bounces, args.max_bounces + 2,
             ", camera only" if args.camera_only else ""))
    cc.render()


main()
