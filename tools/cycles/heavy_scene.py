# Renders a scene written by tools/heavy_scene (scene.xml and its binary PLY meshes) with Blender
# Cycles 3.4 (CPU, headless), as the twin of `render` on the same files, with the settings of
# tools/cycles/cycles_common.py. Used by tools/bench_scaling.sh.
#
#   blender -b --factory-startup --python tools/cycles/heavy_scene.py -- \
#       --scene DIR/scene.xml --out cycles.exr --spp 64 --res 512 --max-bounces 6 [--seed 0] [--threads 0]
#
# What is read of scene.xml is what heavy_scene writes: the sensor's lookat and fov (fov_axis x),
# the constant emitter (the world's colour), and ply shapes with a diffuse or twosided diffuse
# BSDF, directly or in a shapegroup placed by instances (to_world: rotate about y, translate).
# The PLY files are read here by byte slicing (Blender's own PLY importer is a Python loop, minutes
# at 10^7 triangles) into meshes in Mitsuba's coordinates, smooth-shaded: Blender's vertex normals
# are angle-weighted, as the files' are (heavy_scene.cpp), so the file normals are not imported.
# Instances are linked duplicates (objects sharing one mesh), which Cycles instances.
# Blender's start-up and this import are outside Cycles' render job (the EXR's total_time).
import math
import os
from array import array
import sys
import xml.etree.ElementTree as ET

import bpy
from mathutils import Matrix

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_common as cc  # noqa: E402

PLY_SIZES = {"float": 4, "float32": 4, "int": 4, "int32": 4, "uint": 4, "uint32": 4, "uchar": 1,
             "uint8": 1}


def gather(data, first, stride, count, width):
    """Bytes [first, first + width) of each of `count` records of `stride` bytes, packed."""
    out = bytearray(width * count)
    for b in range(width):
        out[b::width] = data[first + b:first + b + stride * (count - 1) + 1:stride]
    return out


def read_ply(path):
    """Positions (flat x, y, z floats) and triangle indices of a binary little-endian PLY of fixed
    vertex records and faces of a uchar count 3 and 32-bit indices, as heavy_scene writes them.
    Byte slicing does the work (Blender's Python has no numpy)."""
    with open(path, "rb") as f:
        props, element, counts = [], None, {}
        while True:
            words = f.readline().decode("ascii").split()
            if not words:
                continue
            if words[0] == "format" and words[1] != "binary_little_endian":
                raise SystemExit("heavy_scene.py: %s is not binary_little_endian" % path)
            if words[0] == "element":
                element = words[1]
                counts[element] = int(words[2])
            elif words[0] == "property" and element == "vertex":
                props.append((words[2], PLY_SIZES[words[1]]))
            elif words[0] == "end_header":
                break
        data = f.read()
    n, m = counts["vertex"], counts["face"]
    stride = sum(size for _, size in props)
    offset = {}
    at = 0
    for name, size in props:
        offset[name] = at
        at += size
    vertex_bytes = data[:n * stride]
    co = bytearray(12 * n)
    for k, axis in enumerate("xyz"):
        packed = gather(vertex_bytes, offset[axis], stride, n, 4)
        for b in range(4):
            co[4 * k + b::12] = packed[b::4]
    faces = data[n * stride:n * stride + 13 * m]
    if len(faces) != 13 * m or faces[0::13].count(3) != m:
        raise SystemExit("heavy_scene.py: %s: faces are not all triangles of 32-bit indices" % path)
    return array("f", co), array("i", gather(faces, 1, 13, m, 12))


def mesh_from_ply(name, path, material):
    positions, indices = read_ply(path)
    triangles = len(indices) // 3
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(positions) // 3)
    mesh.vertices.foreach_set("co", positions)
    mesh.loops.add(len(indices))
    mesh.loops.foreach_set("vertex_index", indices)
    mesh.polygons.add(triangles)
    mesh.polygons.foreach_set("loop_start", array("i", range(0, len(indices), 3)))
    mesh.polygons.foreach_set("loop_total", array("i", [3]) * triangles)
    mesh.polygons.foreach_set("use_smooth", array("b", [1]) * triangles)
    mesh.update(calc_edges=True)
    mesh.materials.append(material)
    return mesh


def floats(text):
    return [float(v) for v in text.replace(",", " ").split()]


def bsdf_material(shape, cache):
    bsdf = shape.find("bsdf")
    if bsdf.get("type") == "twosided":  # Cycles' diffuse is two-sided anyway
        bsdf = bsdf.find("bsdf")
    rgb = tuple(floats(bsdf.find("rgb").get("value")))
    if rgb not in cache:
        cache[rgb] = cc.diffuse_material("diffuse%d" % len(cache), rgb)[0]
    return cache[rgb]


def instance_matrix(instance):
    m = Matrix.Identity(4)
    for t in instance.find("transform"):
        if t.tag == "rotate":
            m = Matrix.Rotation(math.radians(float(t.get("angle"))), 4, "Y") @ m
        elif t.tag == "translate":
            m = Matrix.Translation(floats(t.get("value"))) @ m
    return m


def build_scene(scene_path):
    cc.clear_scene()
    folder = os.path.dirname(os.path.abspath(scene_path))
    root = ET.parse(scene_path).getroot()
    materials, groups = {}, {}
    collection = bpy.context.scene.collection
    for shape in root.findall("shape"):
        kind = shape.get("type")
        if kind == "ply":
            path = os.path.join(folder, shape.find("string").get("value"))
            mesh = mesh_from_ply(os.path.basename(path), path, bsdf_material(shape, materials))
            collection.objects.link(bpy.data.objects.new(mesh.name, mesh))
        elif kind == "shapegroup":
            member = shape.find("shape")
            path = os.path.join(folder, member.find("string").get("value"))
            groups[shape.get("id")] = mesh_from_ply(shape.get("id"), path,
                                                     bsdf_material(member, materials))
        elif kind == "instance":
            obj = bpy.data.objects.new("instance", groups[shape.find("ref").get("id")])
            obj.matrix_world = instance_matrix(shape)
            collection.objects.link(obj)
    sensor = root.find("sensor")
    lookat = sensor.find("transform").find("lookat")
    fov = float(sensor.find("float").get("value"))
    cc.add_camera(floats(lookat.get("origin")), floats(lookat.get("target")),
                  floats(lookat.get("up")), fov, "x")
    world = cc.black_world()
    sky = floats(root.find("emitter").find("rgb").get("value"))
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*sky, 1.0)
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0


def main():
    args = cc.parse_args("heavy_scene.py", res=(512, 512), max_bounces=6,
                         extra=lambda p: p.add_argument("--scene", required=True))
    build_scene(args.scene)
    cc.configure(args)
    print("heavy_scene.py: %s, %dx%d, %d spp, max_bounces %d" %
          (args.scene, args.width, args.height, args.spp, args.max_bounces))
    cc.render()


main()
