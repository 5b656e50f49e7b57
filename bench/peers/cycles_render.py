# Renders a Mitsuba 3 scene with Blender's Cycles for `kiln bench speed`, so
# that the peer and Kiln are measured side by side on the same machine.
#
#   blender -b --factory-startup -noaudio --python cycles_render.py -- \
#       SCENE.xml OUT.exr SPP THREADS SEED [name=value ...]
#
# Reads the subset Cycles can reproduce exactly: `rectangle`, `cube` and `obj`
# shapes, `diffuse` (optionally `twosided`) BSDFs, one-sided `area` emitters,
# a `perspective` sensor given by a `matrix` or `lookat` transform. Anything
# else is an error naming the element, with exit status 2. Cycles is set up as
# an unbiased path tracer at the scene's depth: no clamping, no glossy blur, no
# light threshold, no adaptive sampling, no denoising, a box pixel filter one
# pixel wide (as Kiln's bench renders), the scene's fixed sample count.
# Prints "cycles: render call, S s" with the wall time of the render call alone.
import math
import os
import re
import sys
import time
import xml.etree.ElementTree as ET

import bpy
from mathutils import Matrix, Vector


def fail(msg):
    print("cycles_render: error: " + msg, file=sys.stderr)
    sys.exit(2)


args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(args) < 5:
    fail("usage: -- SCENE.xml OUT.exr SPP THREADS SEED [name=value ...]")
scene_file, out_file, spp, threads, seed = args[0], args[1], int(args[2]), int(args[3]), int(args[4])
overrides = dict(a.split("=", 1) for a in args[5:])
folder = os.path.dirname(os.path.abspath(scene_file))

# Comments go first: Mitsuba's reader (pugixml) accepts "--" inside them, expat does not.
with open(scene_file, encoding="utf-8") as f:
    text = re.sub(r"<!--.*?-->", "", f.read(), flags=re.S)
try:
    root = ET.fromstring(text)
except ET.ParseError as e:
    fail("%s: %s" % (scene_file, e))
defaults = {d.get("name"): d.get("value") for d in root.findall("default")}
defaults.update(overrides)


def where(el):
    return "%s: <%s %s>" % (scene_file, el.tag, " ".join('%s="%s"' % kv for kv in el.attrib.items()))


def value(el, attr="value"):
    v = el.get(attr)
    if v is not None and v.startswith("$"):
        if v[1:] not in defaults:
            fail("%s: no default for %s" % (where(el), v))
        v = defaults[v[1:]]
    return v


def param(el, tag, name):
    for c in el.findall(tag):
        if c.get("name") == name:
            return value(c)
    return None


def rgb(text):
    v = [float(x) for x in text.replace(",", " ").split()]
    return v * 3 if len(v) == 1 else v


def transform(el):
    t = None
    for c in el.findall("transform"):
        if c.get("name") == "to_world":
            t = c
    if t is None:
        return Matrix.Identity(4)
    m = Matrix.Identity(4)
    for op in t:
        if op.tag == "matrix":
            v = [float(x) for x in value(op).replace(",", " ").split()]
            m = Matrix([v[0:4], v[4:8], v[8:12], v[12:16]]) @ m
        elif op.tag in ("translate", "scale"):
            if op.get("value") is not None:
                v = [float(x) for x in value(op).replace(",", " ").split()]
                v = v * 3 if len(v) == 1 else v
            else:
                unit = 1.0 if op.tag == "scale" else 0.0
                v = [float(value(op, k) or unit) for k in "xyz"]
            t = Matrix.Translation(v) if op.tag == "translate" else Matrix.Diagonal(v + [1])
            m = t @ m
        elif op.tag == "rotate":
            if op.get("value") is not None:
                axis = [float(x) for x in value(op).replace(",", " ").split()]
            else:
                axis = [float(value(op, k) or 0) for k in "xyz"]
            angle = math.radians(float(value(op, "angle")))
            m = Matrix.Rotation(angle, 4, Vector(axis).normalized()) @ m
        elif op.tag == "lookat":
            o = Vector([float(x) for x in value(op, "origin").split(",")])
            target = Vector([float(x) for x in value(op, "target").split(",")])
            up = Vector([float(x) for x in (value(op, "up") or "0,1,0").split(",")])
            d = (target - o).normalized()
            left = up.cross(d).normalized()
            new_up = d.cross(left)
            m = Matrix([[left.x, new_up.x, d.x, o.x], [left.y, new_up.y, d.y, o.y],
                        [left.z, new_up.z, d.z, o.z], [0, 0, 0, 1]]) @ m
        else:
            fail("%s: transform <%s> is not read by this script" % (where(op), op.tag))
    return m


def diffuse_colour(el):
    if el.tag != "bsdf":
        fail("%s: expected a bsdf" % where(el))
    if el.get("type") == "twosided":
        inner = el.findall("bsdf")
        if len(inner) != 1:
            fail("%s: twosided needs one nested bsdf" % where(el))
        return diffuse_colour(inner[0])
    if el.get("type") != "diffuse":
        fail("%s: Cycles' comparison reads diffuse BSDFs only" % where(el))
    for c in el:
        if c.get("name") == "reflectance":
            if c.tag == "rgb":
                return rgb(value(c))
            if c.tag == "float":
                return [float(value(c))] * 3
            fail("%s: reflectance must be an rgb or a float" % where(c))
    return [0.5, 0.5, 0.5]


bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
world = bpy.data.worlds.new("black")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0
scene.world = world


def material(colour, radiance=None):
    mat = bpy.data.materials.new("m")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = colour + [1]
    diffuse.inputs["Roughness"].default_value = 0
    if radiance is None:
        links.new(diffuse.outputs["BSDF"], out.inputs["Surface"])
        return mat
    # Mitsuba's area light emits from its front only.
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = radiance + [1]
    emission.inputs["Strength"].default_value = 1
    add = nodes.new("ShaderNodeAddShader")
    links.new(emission.outputs["Emission"], add.inputs[0])
    links.new(diffuse.outputs["BSDF"], add.inputs[1])
    geometry = nodes.new("ShaderNodeNewGeometry")
    mix = nodes.new("ShaderNodeMixShader")
    links.new(geometry.outputs["Backfacing"], mix.inputs["Fac"])
    links.new(add.outputs["Shader"], mix.inputs[1])
    links.new(diffuse.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], out.inputs["Surface"])
    return mat


UNIT_SQUARE = ([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [(0, 1, 2, 3)])
UNIT_CUBE = ([(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)],
             [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)])

bsdfs = {b.get("id"): b for b in root.findall("bsdf") if b.get("id")}
max_depth = -1  # Mitsuba's path integrator without an <integrator>: unlimited
for el in root:
    if el.tag in ("default", "bsdf", "sensor"):
        continue
    if el.tag == "integrator":
        if el.get("type") != "path" and value(el, "type") != "path":
            fail("%s: Cycles' comparison renders the path integrator only" % where(el))
        d = param(el, "integer", "max_depth")
        max_depth = int(d) if d is not None else -1
        continue
    if el.tag != "shape":
        fail("%s: not read by this script" % where(el))
    kind = el.get("type")
    m = transform(el)
    if kind == "obj":
        before = set(bpy.data.objects)
        bpy.ops.wm.obj_import(filepath=os.path.join(folder, param(el, "string", "filename")),
                              forward_axis="Y", up_axis="Z")
        objs = [o for o in bpy.data.objects if o not in before]
    elif kind in ("rectangle", "cube"):
        verts, faces = UNIT_SQUARE if kind == "rectangle" else UNIT_CUBE
        mesh = bpy.data.meshes.new(kind)
        # Vertices in world space; a mirroring to_world reverses the winding so
        # that the front stays where Mitsuba's normal transform puts it.
        world_verts = [(m @ Vector(v + (1,))).xyz for v in verts]
        if m.to_3x3().determinant() < 0:
            faces = [tuple(reversed(f)) for f in faces]
        mesh.from_pydata(world_verts, [], faces)
        obj = bpy.data.objects.new(kind, mesh)
        scene.collection.objects.link(obj)
        objs = [obj]
        m = Matrix.Identity(4)
    else:
        fail("%s: shape %s is not read by this script" % (where(el), kind))
    colour, radiance = [0.5, 0.5, 0.5], None
    for c in el:
        if c.tag == "ref":
            colour = diffuse_colour(bsdfs[c.get("id")])
        elif c.tag == "bsdf":
            colour = diffuse_colour(c)
        elif c.tag == "emitter":
            if c.get("type") != "area":
                fail("%s: emitter %s is not read by this script" % (where(c), c.get("type")))
            r = param(c, "rgb", "radiance")
            if r is None:
                fail("%s: the area light needs an rgb radiance" % where(c))
            radiance = rgb(r)
        elif c.tag not in ("transform", "string", "boolean"):
            fail("%s: <%s> is not read by this script" % (where(el), c.tag))
    mat = material(colour, radiance)
    for obj in objs:
        obj.matrix_world = m @ obj.matrix_world
        obj.data.materials.clear()
        obj.data.materials.append(mat)

sensor = root.find("sensor")
if sensor is None or sensor.get("type") != "perspective":
    fail("%s: needs a perspective sensor" % scene_file)
film = sensor.find("film")
# Mitsuba's hdrfilm defaults.
width = int((param(film, "integer", "width") if film is not None else None) or 768)
height = int((param(film, "integer", "height") if film is not None else None) or 576)
fov = param(sensor, "float", "fov")
if fov is None:
    fail("%s: the sensor needs a fov (this script does not read focal_length)" % where(sensor))
cam_data = bpy.data.cameras.new("camera")
fov_axis = param(sensor, "string", "fov_axis") or "x"
if fov_axis not in ("x", "y"):
    fail("%s: fov_axis %s is not read by this script" % (where(sensor), fov_axis))
cam_data.sensor_fit = "HORIZONTAL" if fov_axis == "x" else "VERTICAL"
cam_data.angle = math.radians(float(fov))
cam_data.clip_start = 1e-4
cam_data.clip_end = 1e8
camera = bpy.data.objects.new("camera", cam_data)
# Mitsuba's camera looks down +z with +x to the left; Blender's down -z with +x right.
camera.matrix_world = transform(sensor) @ Matrix.Diagonal((-1, 1, -1, 1))
scene.collection.objects.link(camera)
scene.camera = camera

scene.render.engine = "CYCLES"
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.render.threads_mode = "FIXED" if threads > 0 else "AUTO"
if threads > 0:
    scene.render.threads = threads
cy = scene.cycles
cy.device = "CPU"
cy.samples = spp
cy.seed = seed
cy.use_adaptive_sampling = False
cy.use_denoising = False
cy.sampling_pattern = "PROGRESSIVE_MULTI_JITTER"
cy.pixel_filter_type = "BOX"
cy.filter_width = 1.0
cy.sample_clamp_direct = 0
cy.sample_clamp_indirect = 0
cy.blur_glossy = 0
cy.light_sampling_threshold = 0
# Mitsuba's max_depth counts path segments (-1: unlimited); Cycles' bounces.
bounces = 1024 if max_depth < 0 else max(0, max_depth - 1)
for b in ("max_bounces", "diffuse_bounces", "glossy_bounces", "transmission_bounces",
          "volume_bounces", "transparent_max_bounces"):
    setattr(cy, b, bounces)
scene.view_settings.view_transform = "Standard"
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.image_settings.exr_codec = "ZIP"
scene.render.filepath = out_file

start = time.perf_counter()
bpy.ops.render.render(write_still=True)
print("cycles: render call, %.3f s" % (time.perf_counter() - start))
