# Renders scenes/cornell_box.xml with Blender Cycles 3.4 (CPU, headless) as an independent reference
# for `render`: same geometry (the scene's OBJ files), reflectances, light, camera and film, and the
# Cycles settings that make the two comparable (issue 11, section 3).
#
#   blender -b --factory-startup --python tools/cycles/cornell_box.py -- \
#       --out cycles.exr --spp 1024 --res 128 --max-bounces 6 [--seed 0] [--threads 0]
#
# Bounces: Mitsuba's max_depth counts the camera segment and the light segment too, Cycles'
# max_bounces counts only the bounces in between, so max_depth = max_bounces + 2 (max_depth 2, direct
# light only, is max_bounces 0). Writes a linear float EXR (channels R, G, B, A), to be read with
# `exrcompare --spp N`: Cycles stores no per-sample variance.
import argparse
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector

SCENE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenes", "cornell_box")

# The light's <spectrum name="radiance" value="400:0, 500:8, 600:15.6, 700:18.4"/> as `render` reads
# it in a 0.6 file (renderer/color.cpp, spectrum_to_rgb: CIE 1931 fit, XYZ -> linear sRGB,
# normalised so that a constant spectrum 1 is RGB 1). tools/cycles/compare_cornell.sh checks these
# figures against the light's pixels in our own render (max_depth 1 shows the emission alone).
LIGHT_RGB = (17.19855, 11.47072, 3.04396)

# Diffuse reflectances of the XML's <bsdf type="diffuse"> elements, per OBJ file.
REFLECTANCE = {
    "light": (0.78, 0.78, 0.78),
    "floor": (0.725, 0.71, 0.68),
    "ceiling": (0.725, 0.71, 0.68),
    "back_wall": (0.725, 0.71, 0.68),
    "red_wall": (0.63, 0.065, 0.05),
    "green_wall": (0.14, 0.45, 0.091),
    "short_block": (0.725, 0.71, 0.68),
    "tall_block": (0.725, 0.71, 0.68),
}

# <sensor>: lookAt origin (278, 273, -800), target (278, 273, -799), up (0, 1, 0); fovAxis y.
ORIGIN = Vector((278.0, 273.0, -800.0))
TARGET = Vector((278.0, 273.0, -799.0))
UP = Vector((0.0, 1.0, 0.0))
FOV_Y_DEG = 39.3077


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="cornell_box.py")
    p.add_argument("--out", required=True, help="output EXR")
    p.add_argument("--spp", type=int, default=1024)
    p.add_argument("--res", type=int, default=256)
    p.add_argument("--max-bounces", type=int, default=6, help="Mitsuba max_depth - 2")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=0, help="0: all cores")
    p.add_argument("--light-casts-no-shadow", action="store_true",
                   help="diagnostic: hide the light quad from shadow rays (it shadows nothing but "
                        "itself here; shows how much of Cycles' deficit is its shadow rays "
                        "hitting the light they aim at)")
    return p.parse_args(argv)


def diffuse_material(name, rgb):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes, links = m.node_tree.nodes, m.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0  # Lambert, not Oren-Nayar
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m, nodes, links, bsdf, out


def light_material(rgb_reflectance):
    # Mitsuba's area light emits from the front side only; Cycles' mesh emission is two-sided, so the
    # strength is multiplied by (1 - Backfacing). The light's diffuse BSDF reflects on both sides.
    m, nodes, links, bsdf, out = diffuse_material("light", rgb_reflectance)
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (*LIGHT_RGB, 1.0)
    geometry = nodes.new("ShaderNodeNewGeometry")
    front = nodes.new("ShaderNodeMath")
    front.operation = "SUBTRACT"
    front.inputs[0].default_value = 1.0
    links.new(geometry.outputs["Backfacing"], front.inputs[1])
    # Cycles mesh emission of strength 1 and colour c is radiance c (W/(m^2 sr) per unit), as
    # Mitsuba's `radiance`; checked on the directly visible light by compare_cornell.sh.
    links.new(front.outputs["Value"], emission.inputs["Strength"])
    add = nodes.new("ShaderNodeAddShader")
    links.new(bsdf.outputs["BSDF"], add.inputs[0])
    links.new(emission.outputs["Emission"], add.inputs[1])
    links.new(add.outputs["Shader"], out.inputs["Surface"])
    m.cycles.sample_as_light = True
    return m


def build_scene(args):
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    scene = bpy.context.scene

    for name, rgb in REFLECTANCE.items():
        before = set(bpy.data.objects)
        # axis_forward='Y', axis_up='Z' makes the importer's axis conversion the identity, so the
        # vertices keep the file's (Mitsuba's) coordinates: millimetres, y up.
        bpy.ops.import_scene.obj(filepath=os.path.join(SCENE_DIR, name + ".obj"),
                                 axis_forward="Y", axis_up="Z")
        imported = [o for o in bpy.data.objects if o not in before]
        mat = light_material(rgb) if name == "light" else diffuse_material(name, rgb)[0]
        for obj in imported:
            obj.data.materials.clear()
            obj.data.materials.append(mat)
            for poly in obj.data.polygons:
                poly.use_smooth = False
            if name == "light" and args.light_casts_no_shadow:
                obj.visible_shadow = False

    # Camera: Blender's camera looks down its local -Z with +Y up; Mitsuba's looks down +Z with
    # image right = dir x up.
    d = (TARGET - ORIGIN).normalized()
    right = d.cross(UP).normalized()
    up = right.cross(d)
    rot = Matrix((right, up, -d)).transposed()
    cam_data = bpy.data.cameras.new("camera")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.lens_unit = "FOV"
    cam_data.angle_y = math.radians(FOV_Y_DEG)
    cam_data.clip_start = 1e-2  # Mitsuba's near_clip / far_clip defaults
    cam_data.clip_end = 1e4
    cam = bpy.data.objects.new("camera", cam_data)
    cam.matrix_world = Matrix.Translation(ORIGIN) @ rot.to_4x4()
    scene.collection.objects.link(cam)
    scene.camera = cam

    # No environment light: the box is closed except towards the camera, and Mitsuba has none.
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    scene.world = world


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
    r.resolution_x = args.res
    r.resolution_y = args.res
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


def main():
    args = parse_args()
    build_scene(args)
    configure(args)
    print("cornell_box.py: %dx%d, %d spp, max_bounces %d (Mitsuba max_depth %d), light RGB %s"
          % (args.res, args.res, args.spp, args.max_bounces, args.max_bounces + 2, LIGHT_RGB))
    bpy.ops.render.render(write_still=True)


main()
