# Renders torrey's Cornell box (../shared/scenes/torrey_cbox/cbox.xml, relative to the repository)
# with Blender Cycles 3.4 (CPU, headless), with the settings of tools/cycles/cycles_common.py: the
# file's OBJ meshes, RGB reflectances, one-sided area light and its <background> of radiance 0.5.
#
#   blender -b --factory-startup --python tools/cycles/torrey_cbox.py -- \
#       --out cycles.exr --spp 1024 --res 128 --max-bounces 6 [--seed 0] [--scene-dir DIR]
#
# Mapping (Blender 3.4):
# - diffuse <rgb reflectance>        <-> Diffuse BSDF of roughness 0 (Lambert), the same RGB.
# - area emitter <rgb radiance>      <-> Emission of strength 1 times (1 - Backfacing): Mitsuba's
#   area light emits from its front side only; its diffuse BSDF is added.
# - <background> radiance 0.5        <-> cycles_common.constant_world.
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_common as cc  # noqa: E402

SCENE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared",
                         "scenes", "torrey_cbox")

WHITE = (0.884774, 0.699933, 0.666224)
# OBJ file -> reflectance, as the XML's <bsdf> elements ("box" and "white" are equal).
REFLECTANCE = {
    "cbox_luminaire": (0.78, 0.78, 0.78),
    "cbox_floor": WHITE,
    "cbox_ceiling": WHITE,
    "cbox_back": WHITE,
    "cbox_greenwall": (0.105092, 0.378697, 0.0762035),
    "cbox_redwall": (0.56581, 0.0447145, 0.0441583),
    "cbox_smallbox": WHITE,
    "cbox_largebox": WHITE,
}
LIGHT_RADIANCE = (5.157, 2.7272, 0.69076)
LUMINAIRE_OFFSET_Y = -0.5  # the XML's <translate y="-0.5"/>
BACKGROUND = 0.5


def light_material(reflectance):
    return cc.front_emission_material("light", reflectance, LIGHT_RADIANCE)


def build_scene(args):
    cc.clear_scene()
    for name, rgb in REFLECTANCE.items():
        before = set(bpy.data.objects)
        # axis_forward='Y', axis_up='Z': the importer's axis conversion is the identity, so the
        # vertices keep the file's coordinates.
        bpy.ops.import_scene.obj(filepath=os.path.join(args.scene_dir, "meshes", name + ".obj"),
                                 axis_forward="Y", axis_up="Z")
        imported = [o for o in bpy.data.objects if o not in before]
        light = name == "cbox_luminaire"
        mat = light_material(rgb) if light else cc.diffuse_material(name, rgb)[0]
        for obj in imported:
            obj.data.materials.clear()
            obj.data.materials.append(mat)
            for poly in obj.data.polygons:
                poly.use_smooth = False
            if light:
                obj.location.y += LUMINAIRE_OFFSET_Y
    # <sensor>: lookAt origin (278, 273, -800), target (278, 273, -799), up (0, 1, 0); fov 39.3077
    # along y.
    cc.add_camera((278.0, 273.0, -800.0), (278.0, 273.0, -799.0), (0.0, 1.0, 0.0), 39.3077, "y")
    cc.constant_world((BACKGROUND,) * 3)


def main():
    def extra(p):
        p.add_argument("--scene-dir", default=SCENE_DIR, help="the folder of torrey's cbox.xml")

    args = cc.parse_args("torrey_cbox.py", res=(128, 128), max_bounces=6, extra=extra)
    build_scene(args)
    cc.configure(args)
    print("torrey_cbox.py: %dx%d, %d spp, max_bounces %d (Mitsuba max_depth %d)"
          % (args.width, args.height, args.spp, args.max_bounces, args.max_bounces + 2))
    cc.render()


main()
