# Renders scenes/cornell_box.xml with Blender Cycles 3.4 (CPU, headless) as an independent reference
# for `render`: same geometry (the scene's OBJ files), reflectances, light, camera and film, and the
# Cycles settings that make the two comparable (tools/cycles/cycles_common.py).
#
#   blender -b --factory-startup --python tools/cycles/cornell_box.py -- \
#       --out cycles.exr --spp 1024 --res 128 --max-bounces 6 [--seed 0] [--threads 0]
#
# Bounces: Mitsuba's max_depth counts the camera segment and the light segment too, Cycles'
# max_bounces counts only the bounces in between, so max_depth = max_bounces + 2 (max_depth 2, direct
# light only, is max_bounces 0). Writes a linear float EXR (channels R, G, B, A), to be read with
# `exrcompare --spp N`: Cycles stores no per-sample variance.
import os
import sys

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_common as cc  # noqa: E402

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


def add_args(p):
    p.add_argument("--light-casts-no-shadow", action="store_true",
                   help="diagnostic: hide the light quad from shadow rays (it shadows nothing but "
                        "itself here; shows how much of Cycles' deficit is its shadow rays "
                        "hitting the light they aim at)")


def light_material(rgb_reflectance):
    return cc.front_emission_material("light", rgb_reflectance, LIGHT_RGB)


def build_scene(args):
    cc.clear_scene()

    for name, rgb in REFLECTANCE.items():
        before = set(bpy.data.objects)
        # axis_forward='Y', axis_up='Z' makes the importer's axis conversion the identity, so the
        # vertices keep the file's (Mitsuba's) coordinates: millimetres, y up.
        bpy.ops.import_scene.obj(filepath=os.path.join(SCENE_DIR, name + ".obj"),
                                 axis_forward="Y", axis_up="Z")
        imported = [o for o in bpy.data.objects if o not in before]
        mat = light_material(rgb) if name == "light" else cc.diffuse_material(name, rgb)[0]
        for obj in imported:
            obj.data.materials.clear()
            obj.data.materials.append(mat)
            for poly in obj.data.polygons:
                poly.use_smooth = False
            if name == "light" and args.light_casts_no_shadow:
                obj.visible_shadow = False

    cc.add_camera(ORIGIN, TARGET, UP, FOV_Y_DEG, "y")
    # No environment light: the box is closed except towards the camera, and Mitsuba has none.
    cc.black_world()


def main():
    args = cc.parse_args("cornell_box.py", res=(256, 256), max_bounces=6, extra=add_args)
    build_scene(args)
    cc.configure(args)
    print("cornell_box.py: %dx%d, %d spp, max_bounces %d (Mitsuba max_depth %d), light RGB %s"
          % (args.width, args.height, args.spp, args.max_bounces, args.max_bounces + 2, LIGHT_RGB))
    cc.render()


main()
