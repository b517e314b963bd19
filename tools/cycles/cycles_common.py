# Shared by the Blender Cycles 3.4 reference scripts in tools/cycles/ (run inside Blender:
# `blender -b --factory-startup --python SCRIPT.py -- ARGS`): the command line, the camera and the
# render settings that make Cycles comparable with `render` — fixed samples and seed; no adaptive
# sampling, denoising, light threshold, clamping or glossy blur; box pixel filter of width 1; every
# bounce limit = max_bounces = Mitsuba's max_depth - 2; a linear float EXR.
#
# Scenes are built in Mitsuba's coordinates (y up), unchanged: Blender's z-up convention matters
# only to Blender's own importers and to its world texture mappings, which each script handles.
import argparse
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector


def parse_args(prog, res=(256, 256), max_bounces=6, extra=None):
    """--out --spp --res (N or WxH) --max-bounces --seed --threads, plus the script's own."""
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog=prog)
    p.add_argument("--out", required=True, help="output EXR")
    p.add_argument("--spp", type=int, default=1024)
    p.add_argument("--res", default="%dx%d" % res, help="N (square) or WxH")
    p.add_argument("--max-bounces", type=int, default=max_bounces, help="Mitsuba max_depth - 2")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=0, help="0: all cores")
    if extra:
        extra(p)
    args = p.parse_args(argv)
    w, _, h = args.res.partition("x")
    args.width, args.height = int(w), int(h or w)
    return args


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)


def add_camera(origin, target, up, fov_deg, fov_axis):
    """Mitsuba's perspective sensor with <lookat>: it looks along target - origin with image right
    = dir x up; Blender's camera looks down its local -z with +y up. fov_axis 'x' or 'y'."""
    origin, target, up = Vector(origin), Vector(target), Vector(up)
    d = (target - origin).normalized()
    right = d.cross(up).normalized()
    true_up = right.cross(d)
    rot = Matrix((right, true_up, -d)).transposed()
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens_unit = "FOV"
    if fov_axis == "x":
        cam_data.sensor_fit = "HORIZONTAL"
        cam_data.angle_x = math.radians(fov_deg)
    else:
        cam_data.sensor_fit = "VERTICAL"
        cam_data.angle_y = math.radians(fov_deg)
    cam_data.clip_start = 1e-2  # Mitsuba's near_clip / far_clip defaults
    cam_data.clip_end = 1e4
    cam = bpy.data.objects.new("camera", cam_data)
    cam.matrix_world = Matrix.Translation(origin) @ rot.to_4x4()
    scene = bpy.context.scene
    scene.collection.objects.link(cam)
    scene.camera = cam
    return cam


def black_world():
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    bpy.context.scene.world = world
    return world


def constant_world(radiance):
    """A constant <background> or `constant` emitter: the world's Background of that colour,
    strength 1. Cycles 3.4 does not light-sample a world that does not vary over directions (its
    LightManager::test_enabled_lights): only BSDF rays find it."""
    world = bpy.data.worlds.new("constant")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*radiance, 1.0)
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0
    bpy.context.scene.world = world
    return world


def envmap_world(image_path, scale=1.0):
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
    background.inputs["Strength"].default_value = scale  # Mitsuba's scale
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


def add_sun(direction, irradiance):
    """Mitsuba's `directional` (irradiance E on a surface facing it, propagating along `direction`)
    <-> a Sun lamp of angle 0 (a delta direction), strength = E in W/m^2 (Cycles' sun strength is
    the irradiance it delivers), its colour E / strength, its local -z along `direction`."""
    strength = max(irradiance)
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = strength
    sun.color = tuple(e / strength for e in irradiance)
    sun.angle = 0.0
    obj = bpy.data.objects.new("sun", sun)
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = Vector(direction).normalized().to_track_quat("-Z", "Y")
    bpy.context.scene.collection.objects.link(obj)
    return obj


def new_material(name):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    m.node_tree.nodes.clear()
    out = m.node_tree.nodes.new("ShaderNodeOutputMaterial")
    return m, m.node_tree.nodes, m.node_tree.links, out


def diffuse_material(name, rgb):
    m, nodes, links, out = new_material(name)
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0  # Lambert, not Oren-Nayar
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m, nodes, links, bsdf, out


def front_emission_material(name, reflectance, radiance):
    """Mitsuba's area emitter on a diffuse surface: Cycles' mesh emission is two-sided and
    Mitsuba's area light emits from the front side only, so an Emission of colour `radiance` (RGB,
    W/(m^2 sr)) and strength (1 - Backfacing), added to a Lambert BSDF of `reflectance` (which
    reflects on both sides), sampled as a light. Cycles' strength 1 and colour c is radiance c,
    as Mitsuba's `radiance` (checked on the directly seen light by compare_cornell.sh)."""
    m, nodes, links, bsdf, out = diffuse_material(name, reflectance)
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (*radiance, 1.0)
    geometry = nodes.new("ShaderNodeNewGeometry")
    front = nodes.new("ShaderNodeMath")
    front.operation = "SUBTRACT"
    front.inputs[0].default_value = 1.0
    links.new(geometry.outputs["Backfacing"], front.inputs[1])
    links.new(front.outputs["Value"], emission.inputs["Strength"])
    add = nodes.new("ShaderNodeAddShader")
    links.new(bsdf.outputs["BSDF"], add.inputs[0])
    links.new(emission.outputs["Emission"], add.inputs[1])
    links.new(add.outputs["Shader"], out.inputs["Surface"])
    m.cycles.sample_as_light = True
    return m


def add_mesh(name, vertices, faces, material, smooth=False):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [], [tuple(f) for f in faces])
    mesh.update()
    for poly in mesh.polygons:
        poly.use_smooth = smooth
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def configure(args):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = args.spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.use_preview_denoising = False
    c.seed = args.seed
    c.use_animated_seed = False
    c.light_sampling_threshold = 0.0
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.max_bounces = args.max_bounces
    c.diffuse_bounces = args.max_bounces
    c.glossy_bounces = args.max_bounces
    c.transmission_bounces = args.max_bounces
    c.volume_bounces = args.max_bounces
    c.transparent_max_bounces = args.max_bounces
    c.min_light_bounces = 0
    c.min_transparent_bounces = 0
    c.film_exposure = 1.0
    c.caustics_reflective = True
    c.caustics_refractive = True
    scene.render.film_transparent = False

    r = scene.render
    r.resolution_x = args.width
    r.resolution_y = args.height
    r.resolution_percentage = 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.use_compositing = False
    r.use_sequencer = False
    r.dither_intensity = 0.0
    if args.threads > 0:
        r.threads_mode = "FIXED"
        r.threads = args.threads

    v = scene.view_settings
    v.view_transform = "Standard"
    v.look = "None"
    v.exposure = 0.0
    v.gamma = 1.0
    scene.display_settings.display_device = "sRGB"

    im = r.image_settings
    im.file_format = "OPEN_EXR"
    im.color_depth = "32"
    im.exr_codec = "ZIP"
    im.color_mode = "RGBA"
    r.use_file_extension = False
    r.filepath = os.path.abspath(args.out)


def render():
    bpy.ops.render.render(write_still=True)
