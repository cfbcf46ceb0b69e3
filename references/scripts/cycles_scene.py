"""Rebuild a furnace scene (JSON format 1) in Blender Cycles and render it to a float EXR.

Usage:
  blender -b --factory-startup -P references/scripts/cycles_scene.py -- \
      SCENE.json OUT.exr [--spp N] [--seed S] [--size WxH] [--threads T] [--mesh-lights]

Conventions follow /work/shared/notes/reference-renderers.md (measured for Cycles 3.4):
  * emitters: pixel value = Strength x Color (radiance).  Emission is one-sided (right-hand-rule
    normal side) unless "two_sided" is true.
  * an emissive *rectangular* quad becomes an AREA light (RECTANGLE), because Cycles 3.4's
    next-event estimation from emissive meshes is measurably biased low.  Area-light radiance is
    L = P / (4 A), so energy P = L_max * 4 * A and colour = L / L_max.  The light is made visible
    to the camera, and a black no-closure quad is put just behind it so it is opaque (like our
    black emitter) and one-sided.  --mesh-lights turns this off (emissive meshes everywhere).
  * Lambert = Diffuse BSDF with roughness 0.
  * camera: sensor_fit VERTICAL, angle = vertical FOV; right = forward x up, looks down local -Z.
  * quad (v0,v1,v2,v3) -> triangles (v0,v1,v2), (v0,v2,v3); OBJ polygons are fan-triangulated
    the same way.  Coordinates are used as they are (no axis conversion).
  * every default that biases the estimate is switched off (see configure_render()).
"""
import json
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector


# ---------------------------------------------------------------------------- arguments
def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    opts = {"spp": None, "seed": None, "size": None, "threads": 2, "mesh_lights": False}
    pos = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--spp":
            opts["spp"] = int(argv[i + 1]); i += 2
        elif a == "--seed":
            opts["seed"] = int(argv[i + 1]); i += 2
        elif a == "--size":
            w, h = argv[i + 1].lower().split("x")
            opts["size"] = (int(w), int(h)); i += 2
        elif a == "--threads":
            opts["threads"] = int(argv[i + 1]); i += 2
        elif a == "--mesh-lights":
            opts["mesh_lights"] = True; i += 1
        elif a.startswith("--"):
            sys.exit("cycles_scene.py: unknown option " + a)
        else:
            pos.append(a); i += 1
    if len(pos) != 2:
        sys.exit("usage: blender -b --factory-startup -P cycles_scene.py -- SCENE.json OUT.exr "
                 "[--spp N] [--seed S] [--size WxH] [--threads T] [--mesh-lights]")
    opts["scene"], opts["out"] = os.path.abspath(pos[0]), os.path.abspath(pos[1])
    return opts


# ---------------------------------------------------------------------------- geometry
def read_obj(path):
    """Tiny OBJ reader: 'v x y z' and 'f a[/t[/n]] b c ...' (1-based or negative indices).
    Polygons are fan-triangulated (v0, vi, vi+1), like furnace's quad split."""
    verts, tris = [], []
    with open(path) as f:
        for line in f:
            p = line.split()
            if not p or p[0].startswith("#"):
                continue
            if p[0] == "v":
                verts.append(tuple(float(x) for x in p[1:4]))
            elif p[0] == "f":
                idx = []
                for tok in p[1:]:
                    k = int(tok.split("/")[0])
                    idx.append(k - 1 if k > 0 else len(verts) + k)
                for j in range(1, len(idx) - 1):
                    tris.append((idx[0], idx[j], idx[j + 1]))
    return verts, tris


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def add(a, b): return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def norm(a): return math.sqrt(dot(a, a))


def quad_rectangle(v):
    """(origin v0, edge a = v1-v0, edge b = v3-v0) if the quad is a planar rectangle, else None."""
    a, b = sub(v[1], v[0]), sub(v[3], v[0])
    la, lb = norm(a), norm(b)
    if la == 0 or lb == 0:
        return None
    tol = 1e-6 * max(la, lb)
    if abs(dot(a, b)) > tol * max(la, lb) or norm(sub(v[2], add(v[0], add(a, b)))) > tol:
        return None
    return v[0], a, b


def add_mesh(name, verts, tris, mat):
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(v) for v in verts], [], [tuple(t) for t in tris])
    me.validate(clean_customdata=False)
    for poly in me.polygons:
        poly.use_smooth = False  # flat: shading normal = geometric normal
    me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    no_terminator_offset(ob)
    return ob


def no_terminator_offset(ob):
    for holder in (ob, getattr(ob, "cycles", None)):
        if holder is not None and hasattr(holder, "shadow_terminator_geometry_offset"):
            holder.shadow_terminator_geometry_offset = 0.0
        if holder is not None and hasattr(holder, "shadow_terminator_offset"):
            holder.shadow_terminator_offset = 0.0


def add_sphere(name, centre, radius, mat):
    """A true sphere: a one-point point cloud (Cycles renders points as spheres) made with
    Geometry Nodes 'Mesh to Points'."""
    me = bpy.data.meshes.new(name)
    me.from_pydata([(0.0, 0.0, 0.0)], [], [])
    ob = bpy.data.objects.new(name, me)
    ob.location = Vector(centre)
    bpy.context.scene.collection.objects.link(ob)
    ng = bpy.data.node_groups.new(name + "-points", "GeometryNodeTree")
    ng.inputs.new("NodeSocketGeometry", "Geometry")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    n_in = ng.nodes.new("NodeGroupInput")
    n_out = ng.nodes.new("NodeGroupOutput")
    m2p = ng.nodes.new("GeometryNodeMeshToPoints")
    m2p.inputs["Radius"].default_value = float(radius)
    setm = ng.nodes.new("GeometryNodeSetMaterial")
    setm.inputs["Material"].default_value = mat
    ng.links.new(n_in.outputs["Geometry"], m2p.inputs["Mesh"])
    ng.links.new(m2p.outputs["Points"], setm.inputs["Geometry"])
    ng.links.new(setm.outputs["Geometry"], n_out.inputs["Geometry"])
    mod = ob.modifiers.new("points", "NODES")
    mod.node_group = ng
    return ob


# ---------------------------------------------------------------------------- materials
def new_material(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.target = "CYCLES"
    return mat, nt, out


def emission_node(nt, rgb, two_sided):
    """Emission of radiance rgb; one-sided (front = right-hand-rule normal side) unless two_sided.
    Returns the output socket."""
    lmax = max(rgb)
    em = nt.nodes.new("ShaderNodeEmission")
    em.inputs["Color"].default_value = (rgb[0] / lmax, rgb[1] / lmax, rgb[2] / lmax, 1.0)
    em.inputs["Strength"].default_value = lmax
    if two_sided:
        return em.outputs["Emission"]
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    mix = nt.nodes.new("ShaderNodeMixShader")  # back face: input 2 unconnected = no closure (black)
    nt.links.new(geo.outputs["Backfacing"], mix.inputs["Fac"])
    nt.links.new(em.outputs["Emission"], mix.inputs[1])
    return mix.outputs["Shader"]


def build_material(name, m):
    mat, nt, out = new_material(name)
    if m["type"] == "diffuse":
        a = m["albedo"]
        d = nt.nodes.new("ShaderNodeBsdfDiffuse")
        d.inputs["Color"].default_value = (a[0], a[1], a[2], 1.0)
        d.inputs["Roughness"].default_value = 0.0  # Lambert
        shader = d.outputs["BSDF"]
        e = m.get("emission", [0, 0, 0])
        if max(e) > 0:
            s = nt.nodes.new("ShaderNodeAddShader")
            nt.links.new(shader, s.inputs[0])
            nt.links.new(emission_node(nt, e, m.get("two_sided", False)), s.inputs[1])
            shader = s.outputs["Shader"]
        nt.links.new(shader, out.inputs["Surface"])
    elif m["type"] == "emission":
        r = m["radiance"]
        if max(r) > 0:
            nt.links.new(emission_node(nt, r, m.get("two_sided", False)), out.inputs["Surface"])
        # else: no closure = black absorber
    else:
        sys.exit("cycles_scene.py: material %s: unsupported type %r" % (name, m["type"]))
    return mat


def black_material():
    mat, nt, out = new_material("__black_no_closure")
    return mat  # Surface unconnected: no closure, absorbs everything, emits nothing


# ---------------------------------------------------------------------------- area lights
def add_area_light(name, rect, radiance, blocker_mat, blocker_offset):
    """Rectangle (v0, a, b) emitting towards n = a x b with radiance L."""
    v0, a, b = rect
    la, lb = norm(a), norm(b)
    n = cross(a, b)
    n = tuple(c / norm(n) for c in n)
    x = tuple(c / la for c in a)
    z = tuple(-c for c in n)          # Blender area lights emit along local -Z
    y = cross(z, x)                   # right-handed frame: x cross y = z
    centre = add(v0, tuple(0.5 * (a[i] + b[i]) for i in range(3)))
    area = la * lb
    lmax = max(radiance)
    ld = bpy.data.lights.new(name, "AREA")
    ld.shape = "RECTANGLE"
    ld.size = la
    ld.size_y = lb
    ld.energy = lmax * 4.0 * area     # Cycles 3.4: L = P / (4 A)
    ld.color = tuple(c / lmax for c in radiance)
    if hasattr(ld, "spread"):
        ld.spread = math.pi           # full Lambertian emitter
    ld.use_shadow = True
    if hasattr(ld, "cycles"):
        for attr, val in (("use_multiple_importance_sampling", True), ("cast_shadow", True),
                          ("max_bounces", 1024), ("is_portal", False)):
            if hasattr(ld.cycles, attr):
                setattr(ld.cycles, attr, val)
    ob = bpy.data.objects.new(name, ld)
    m = Matrix(((x[0], y[0], z[0], centre[0]),
                (x[1], y[1], z[1], centre[1]),
                (x[2], y[2], z[2], centre[2]),
                (0.0, 0.0, 0.0, 1.0)))
    ob.matrix_world = m
    bpy.context.scene.collection.objects.link(ob)
    ob.visible_camera = True
    for attr in ("visible_diffuse", "visible_glossy", "visible_transmission", "visible_volume_scatter"):
        if hasattr(ob, attr):
            setattr(ob, attr, True)
    # opaque black quad just behind the light (on the -n side), so the light is opaque and one-sided
    off = tuple(-blocker_offset * c for c in n)
    q = [add(v0, off), add(add(v0, a), off), add(add(add(v0, a), b), off), add(add(v0, b), off)]
    add_mesh(name + " (blocker)", q, [(0, 1, 2), (0, 2, 3)], blocker_mat)
    return ob, area


# ---------------------------------------------------------------------------- camera & render
def add_camera(cam_json, diag):
    eye, target = cam_json["eye"], cam_json["target"]
    up = cam_json.get("up", [0, 1, 0])
    f = sub(target, eye); f = tuple(c / norm(f) for c in f)
    r = cross(f, up); r = tuple(c / norm(r) for c in r)
    u = cross(r, f)
    cd = bpy.data.cameras.new("camera")
    cd.type = "PERSP"
    cd.sensor_fit = "VERTICAL"
    cd.angle = math.radians(cam_json["fov"])
    cd.shift_x = cd.shift_y = 0.0
    cd.clip_start = 1e-6 * diag
    cd.clip_end = 100.0 * diag
    ob = bpy.data.objects.new("camera", cd)
    ob.matrix_world = Matrix(((r[0], u[0], -f[0], eye[0]),
                              (r[1], u[1], -f[1], eye[1]),
                              (r[2], u[2], -f[2], eye[2]),
                              (0.0, 0.0, 0.0, 1.0)))
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.scene.camera = ob
    return ob


def configure_render(scene, opts, width, height, spp, seed, out):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    if hasattr(c, "use_preview_denoising"):
        c.use_preview_denoising = False
    c.seed = seed
    c.use_animated_seed = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0
    c.light_sampling_threshold = 0.0
    for attr in ("max_bounces", "diffuse_bounces", "glossy_bounces", "transmission_bounces",
                 "volume_bounces", "transparent_max_bounces"):
        setattr(c, attr, 128)
    c.min_light_bounces = 0
    c.min_transparent_bounces = 0
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.pixel_filter_type = "BOX"
    c.film_exposure = 1.0
    if hasattr(c, "use_auto_tile"):
        c.use_auto_tile = False
    scene.render.film_transparent = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = opts["threads"]
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    scene.render.use_border = False
    scene.render.dither_intensity = 0.0
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    scene.render.use_motion_blur = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.view_settings.use_curve_mapping = False
    im = scene.render.image_settings
    im.file_format = "OPEN_EXR"
    im.color_mode = "RGB"
    im.color_depth = "32"
    im.exr_codec = "ZIP"
    im.use_preview = False
    scene.render.use_file_extension = False
    scene.render.filepath = out
    # world: black, strength 0
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    bg.inputs["Strength"].default_value = 0.0
    scene.world = world


def main():
    opts = parse_args()
    with open(opts["scene"]) as f:
        sj = json.load(f)
    if sj.get("format") != 1:
        sys.exit("cycles_scene.py: only scene format 1 is supported")
    base = os.path.dirname(opts["scene"])
    rj = sj.get("render", {})
    cam = sj["camera"]
    width, height = opts["size"] or (cam.get("width", 256), cam.get("height", 256))
    spp = opts["spp"] if opts["spp"] is not None else rj.get("spp", 16)
    seed = opts["seed"] if opts["seed"] is not None else rj.get("seed", 0)

    # empty the factory scene
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob, do_unlink=True)
    scene = bpy.context.scene

    mats = {name: build_material(name, m) for name, m in sj["materials"].items()}
    black = black_material()

    # geometry first (to know the scene's size for offsets and clipping)
    shapes = []
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    for k, s in enumerate(sj["shapes"]):
        name = s.get("name", "shape%d" % k)
        t = s["type"]
        if t == "quad":
            v = [tuple(map(float, p)) for p in s["vertices"]]
            shapes.append((name, t, s, v, [(0, 1, 2), (0, 2, 3)]))
        elif t == "triangle":
            v = [tuple(map(float, p)) for p in s["vertices"]]
            shapes.append((name, t, s, v, [(0, 1, 2)]))
        elif t == "mesh":
            path = os.path.join(base, s["file"])
            if not path.lower().endswith(".obj"):
                sys.exit("cycles_scene.py: %s: only OBJ meshes are supported" % path)
            v, tris = read_obj(path)
            shapes.append((name, t, s, v, tris))
        elif t == "sphere":
            c, r = s["centre"], float(s["radius"])
            v = [(c[0] - r, c[1] - r, c[2] - r), (c[0] + r, c[1] + r, c[2] + r)]
            shapes.append((name, t, s, v, None))
        else:
            sys.exit("cycles_scene.py: shape %s: unsupported type %r" % (name, t))
        for p in v:
            for i in range(3):
                lo[i] = min(lo[i], p[i]); hi[i] = max(hi[i], p[i])
    diag = norm(sub(hi, lo)) or 1.0
    blocker_offset = 2e-5 * diag

    lights = []
    for name, t, s, v, tris in shapes:
        m = sj["materials"][s["material"]]
        mat = mats[s["material"]]
        rect = quad_rectangle(v) if t == "quad" else None
        if (not opts["mesh_lights"] and m["type"] == "emission" and rect is not None
                and not m.get("two_sided", False) and max(m["radiance"]) > 0):
            ob, area = add_area_light(name, rect, m["radiance"], black, blocker_offset)
            lights.append({"shape": name, "area": area, "energy": ob.data.energy,
                           "color": list(ob.data.color)})
        elif t == "sphere":
            add_sphere(name, s["centre"], s["radius"], mat)
        else:
            add_mesh(name, v, tris, mat)

    add_camera(cam, diag)
    configure_render(scene, opts, width, height, spp, seed, opts["out"])
    print("cycles_scene: %dx%d, %d spp, seed %d, %d area light(s) %s, camera angle_y %.6f deg"
          % (width, height, spp, seed, len(lights), lights,
             math.degrees(scene.camera.data.angle_y)))
    bpy.ops.render.render(write_still=True)
    print("cycles_scene: wrote", opts["out"])


main()
