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
# - envmap                                <-> the world, see world() below.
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


def world(image_path):
    """Mitsuba 3's envmap in Cycles. Mitsuba (renderer/emitter/envmap.h): a direction d (y up) is
    at u = atan2(d.x, -d.z) / 2 pi, v = acos(d.y) / pi (v = 0 the top row); texel (i, j) of a W x H
    map sits at u = (i + 1/2) / W, v = j / (H - 1), bilinear between. Cycles' Environment Texture
    has another convention (z up, rows at cell centres, v = (j + 1/2) / H), so instead of it the
    world computes Mitsuba's (u, v) from the direction with math nodes and reads the map through an
    Image Texture (linear interpolation, repeat) at Blender's image coordinates
    (u, 1 - (v (H - 1) + 1/2) / H) (Blender's rows run bottom-up): the same texels, the same
    bilinear weights. The scene is in Mitsuba's coordinates, so the world direction is d itself."""
    image = bpy.data.images.load(image_path)
    image.colorspace_settings.name = "Non-Color"  # the file's linear values, untouched
    h = image.size[1]
    w = bpy.data.worlds.new("envmap")
    w.use_nodes = True
    nodes, links = w.node_tree.nodes, w.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputWorld")
    background = nodes.new("ShaderNodeBackground")
    background.inputs["Strength"].default_value = 1.0  # Mitsuba's scale
    coords = nodes.new("ShaderNodeTexCoord")
    normalize = nodes.new("ShaderNodeVectorMath")
    normalize.operation = "NORMALIZE"
    links.new(coords.outputs["Generated"], normalize.inputs[0])
    xyz = nodes.new("ShaderNodeSeparateXYZ")
    links.new(normalize.outputs["Vector"], xyz.inputs[0])

    def math_node(op, a, b=None, c=None):
        n = nodes.new("ShaderNodeMath")
        n.operation = op
        for i, x in enumerate((a, b, c)):
            if x is None:
                continue
            if isinstance(x, (int, float)):
                n.inputs[i].default_value = float(x)
            else:
                links.new(x, n.inputs[i])
        return n.outputs["Value"]

    minus_z = math_node("MULTIPLY", xyz.outputs["Z"], -1.0)
    phi = math_node("ARCTAN2", xyz.outputs["X"], minus_z)          # atan2(d.x, -d.z)
    u = math_node("MULTIPLY", phi, 1.0 / (2.0 * math.pi))            # repeat wraps it
    theta = math_node("ARCCOSINE", xyz.outputs["Y"])
    v_image = math_node("MULTIPLY_ADD", theta, -(h - 1) / (math.pi * h), (h - 0.5) / h)
    uv = nodes.new("ShaderNodeCombineXYZ")
    links.new(u, uv.inputs["X"])
    links.new(v_image, uv.inputs["Y"])
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = "Linear"
    tex.extension = "REPEAT"
    tex.projection = "FLAT"
    links.new(uv.outputs["Vector"], tex.inputs["Vector"])
    links.new(tex.outputs["Color"], background.inputs["Color"])
    links.new(background.outputs["Background"], out.inputs["Surface"])
    # Importance sampling of the world, combined by MIS with BSDF samples (as ours: a 2-D
    # piecewise-constant distribution over the map's luminance), at the map's resolution.
    w.cycles.sampling_method = "MANUAL"
    w.cycles.sample_map_resolution = image.size[0]
    bpy.context.scene.world = w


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
    world(os.path.abspath(args.env) if args.env else ENV_MAP)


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
