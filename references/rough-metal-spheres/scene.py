# Blender 3.4 script written by furnace 0.1.0 (furnace export --to blender) from
# scenes/rough-metal-spheres.json (scene SHA-256 53ba0941d6d92eef6019c5e527e7e73572d0ab9efefe43e707cbf2c1d7eb9779).
# Render: blender -b --factory-startup -P THIS.py -- OUT.exr [--spp N] [--seed S] [--threads T]
true, false, null = True, False, None
SCENE = {"camera":{"cycles":{"angle":0.62831853071795862},"eye":[0,1.5,-5.5],"fov":36,"height":256,"target":[0,0.90000000000000002,0],"up":[0,1,0],"width":256},"description":"Two GGX conductor spheres on a grey floor, under a square light and a dim sky: white of roughness 1 and gold-tinted of roughness 0.5, where the masking convention shows (Smith's uncorrelated G1 G1, as Cycles 3.4's Glossy BSDF, against the height-correlated G2: 4.5 % at the white sphere's rim), for comparison with Cycles.","format":1,"lights":[{"name":"sky","radiance":[0.29999999999999999,0.34999999999999998,0.45000000000000001],"type":"environment"}],"materials":{"floor":{"albedo":[0.5,0.5,0.5],"type":"diffuse"},"gold":{"roughness":0.5,"specular":[0.94999999999999996,0.75,0.40000000000000002],"type":"conductor"},"light":{"cycles_emission":{"color":[1.0,1.0,1.0],"strength":12.0},"radiance":[12,12,12],"type":"emission"},"metal":{"roughness":1.0,"specular":[1,1,1],"type":"conductor"}},"render":{"accelerator":"bvh","integrator":"path","max_depth":64,"seed":0,"spp":64},"shapes":[{"material":"floor","name":"floor","quad_vertices":[[-6,0,-6],[-6,0,6],[6,0,6],[6,0,-6]],"triangles":[[0,1,2],[0,2,3]],"type":"quad","vertices":[[-6,0,-6],[-6,0,6],[6,0,6],[6,0,-6]]},{"area_light":true,"cycles":{"color":[1.0,1.0,1.0],"energy":192.0,"size":2.0,"size_y":2.0},"material":"light","name":"light","quad_vertices":[[-1,4,-1.5],[1,4,-1.5],[1,4,0.5],[-1,4,0.5]],"triangles":[[0,1,2],[0,2,3]],"type":"quad","vertices":[[-1,4,-1.5],[1,4,-1.5],[1,4,0.5],[-1,4,0.5]]},{"centre":[-1.1000000000000001,1,0],"material":"metal","name":"metal sphere","radius":1,"type":"sphere"},{"centre":[1.1000000000000001,1,0],"material":"gold","name":"gold sphere","radius":1,"type":"sphere"}]}
EXPORT = {"width": 256, "height": 256, "spp": 256, "seed": 1, "threads": 2,
          "diagonal": 17.435595774162696, "environment": [0.29999999999999999, 0.34999999999999998, 0.45000000000000001], "scene_sha256": "53ba0941d6d92eef6019c5e527e7e73572d0ab9efefe43e707cbf2c1d7eb9779"}
# --- furnace's Cycles scene builder (harness/src/export/blender_builder.py, appended to the data above
# by `furnace export --to blender`; conversions in docs/references.md) ---
# Usage: blender -b --factory-startup -P scene.py -- OUT.exr [--spp N] [--seed S] [--threads T]
import math
import sys

import bpy
from mathutils import Matrix


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    opts = {"spp": EXPORT["spp"], "seed": EXPORT["seed"], "threads": EXPORT["threads"], "out": None}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in ("--spp", "--seed", "--threads") and i + 1 < len(argv):
            opts[a[2:]] = int(argv[i + 1]); i += 2
        elif a.startswith("--") or opts["out"] is not None:
            sys.exit("scene.py: usage: blender -b --factory-startup -P scene.py -- OUT.exr "
                     "[--spp N] [--seed S] [--threads T]")
        else:
            opts["out"] = a; i += 1
    if opts["out"] is None:
        sys.exit("scene.py: no output EXR given")
    return opts


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def add(a, b): return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
def scale(a, s): return (a[0] * s, a[1] * s, a[2] * s)
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def norm(a): return math.sqrt(dot(a, a))
def unit(a): return scale(a, 1.0 / norm(a))


def no_terminator_offset(ob):
    for holder in (ob, getattr(ob, "cycles", None)):
        for attr in ("shadow_terminator_geometry_offset", "shadow_terminator_offset"):
            if holder is not None and hasattr(holder, attr):
                setattr(holder, attr, 0.0)


def link(ob):
    bpy.context.scene.collection.objects.link(ob)
    return ob


def add_mesh(name, verts, tris, mat):
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(v) for v in verts], [], [tuple(t) for t in tris])
    me.validate(clean_customdata=False)
    for poly in me.polygons:
        poly.use_smooth = False  # flat: shading normal = geometric normal
    me.materials.append(mat)
    ob = link(bpy.data.objects.new(name, me))
    no_terminator_offset(ob)
    return ob


def add_sphere_mesh(name, centre, radius, mat):
    """A sphere that rays may hit from inside: a smooth-shaded icosphere of 20 x 4^7 triangles (its
    facets lie within 1e-5 radius of the sphere). Cycles 3.4's point primitive is invisible from
    inside (measured: a camera inside an emissive point sees black), so it cannot be glass."""
    import bmesh
    me = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=7, radius=float(radius))
    bm.to_mesh(me)
    bm.free()
    for poly in me.polygons:
        poly.use_smooth = True
    me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    ob.location = tuple(centre)
    link(ob)
    no_terminator_offset(ob)
    return ob


def add_sphere(name, centre, radius, mat):
    """An exact sphere seen from outside only: a one-point point cloud (Cycles renders points as
    spheres) from Geometry Nodes."""
    me = bpy.data.meshes.new(name)
    me.from_pydata([(0.0, 0.0, 0.0)], [], [])
    ob = bpy.data.objects.new(name, me)
    ob.location = tuple(centre)
    link(ob)
    ng = bpy.data.node_groups.new(name + "-points", "GeometryNodeTree")
    ng.inputs.new("NodeSocketGeometry", "Geometry")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    n_in, n_out = ng.nodes.new("NodeGroupInput"), ng.nodes.new("NodeGroupOutput")
    m2p = ng.nodes.new("GeometryNodeMeshToPoints")
    m2p.inputs["Radius"].default_value = float(radius)
    setm = ng.nodes.new("GeometryNodeSetMaterial")
    setm.inputs["Material"].default_value = mat
    ng.links.new(n_in.outputs["Geometry"], m2p.inputs["Mesh"])
    ng.links.new(m2p.outputs["Points"], setm.inputs["Geometry"])
    ng.links.new(setm.outputs["Geometry"], n_out.inputs["Geometry"])
    ob.modifiers.new("points", "NODES").node_group = ng
    return ob


def new_material(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.target = "CYCLES"
    return mat, nt, out


def rgba(c):
    return (float(c[0]), float(c[1]), float(c[2]), 1.0)


def colour_socket(nt, value, target):
    """Connects an RGB or a texture (checker, image) to the colour input `target`."""
    if isinstance(value, list):
        target.default_value = rgba(value)
        return
    if value["type"] == "checker":
        # parity of floor(x/s) + floor(y/s) + floor(z/s) in world space; even -> colors[0].
        geo = nt.nodes.new("ShaderNodeNewGeometry")
        div = nt.nodes.new("ShaderNodeVectorMath"); div.operation = "DIVIDE"
        div.inputs[1].default_value = (value["scale"],) * 3
        flo = nt.nodes.new("ShaderNodeVectorMath"); flo.operation = "FLOOR"
        dsum = nt.nodes.new("ShaderNodeVectorMath"); dsum.operation = "DOT_PRODUCT"
        dsum.inputs[1].default_value = (1.0, 1.0, 1.0)
        nt.links.new(geo.outputs["Position"], div.inputs[0])
        nt.links.new(div.outputs["Vector"], flo.inputs[0])
        nt.links.new(flo.outputs["Vector"], dsum.inputs[0])
        # s - 2 floor(s / 2): 0 or 1 for any sign of s (sums of floors are integers)
        half = nt.nodes.new("ShaderNodeMath"); half.operation = "MULTIPLY"; half.inputs[1].default_value = 0.5
        hfl = nt.nodes.new("ShaderNodeMath"); hfl.operation = "FLOOR"
        two = nt.nodes.new("ShaderNodeMath"); two.operation = "MULTIPLY"; two.inputs[1].default_value = 2.0
        par = nt.nodes.new("ShaderNodeMath"); par.operation = "SUBTRACT"
        nt.links.new(dsum.outputs["Value"], half.inputs[0])
        nt.links.new(half.outputs[0], hfl.inputs[0])
        nt.links.new(hfl.outputs[0], two.inputs[0])
        nt.links.new(dsum.outputs["Value"], par.inputs[0])
        nt.links.new(two.outputs[0], par.inputs[1])
        mix = nt.nodes.new("ShaderNodeMixRGB"); mix.blend_type = "MIX"
        nt.links.new(par.outputs[0], mix.inputs["Fac"])
        mix.inputs["Color1"].default_value = rgba(value["colors"][0])
        mix.inputs["Color2"].default_value = rgba(value["colors"][1])
        nt.links.new(mix.outputs["Color"], target)
        return
    if value["type"] == "image":
        tex = nt.nodes.new("ShaderNodeTexImage")
        tex.image = bpy.data.images.load(value["path"])
        tex.image.colorspace_settings.name = "Non-Color" if value.get("linear") else "sRGB"
        tex.interpolation = "Closest"
        nt.links.new(tex.outputs["Color"], target)
        return
    sys.exit("scene.py: unknown texture %r" % value["type"])


def emission_shader(nt, emission, two_sided):
    em = nt.nodes.new("ShaderNodeEmission")
    em.inputs["Color"].default_value = rgba(emission["color"])
    em.inputs["Strength"].default_value = emission["strength"]
    if two_sided:
        return em.outputs["Emission"]
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    mix = nt.nodes.new("ShaderNodeMixShader")  # back face: input 2 unconnected = no closure (black)
    nt.links.new(geo.outputs["Backfacing"], mix.inputs["Fac"])
    nt.links.new(em.outputs["Emission"], mix.inputs[1])
    return mix.outputs["Shader"]


def build_material(name, m):
    mat, nt, out = new_material(name)
    t = m["type"]
    shader = None
    if t == "diffuse":
        d = nt.nodes.new("ShaderNodeBsdfDiffuse")
        colour_socket(nt, m["albedo"], d.inputs["Color"])
        d.inputs["Roughness"].default_value = 0.0  # Lambert, not Oren-Nayar
        shader = d.outputs["BSDF"]
    elif t == "mirror":
        g = nt.nodes.new("ShaderNodeBsdfGlossy"); g.distribution = "SHARP"
        g.inputs["Color"].default_value = rgba(m.get("specular", [1, 1, 1]))
        shader = g.outputs["BSDF"]
    elif t == "conductor":
        g = nt.nodes.new("ShaderNodeBsdfGlossy"); g.distribution = "GGX"
        g.inputs["Color"].default_value = rgba(m.get("specular", [1, 1, 1]))
        g.inputs["Roughness"].default_value = float(m.get("roughness", 0.3))  # alpha = roughness^2
        shader = g.outputs["BSDF"]
    elif t in ("dielectric", "rough-dielectric"):
        g = nt.nodes.new("ShaderNodeBsdfGlass")
        g.distribution = "SHARP" if t == "dielectric" else "GGX"
        g.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        g.inputs["IOR"].default_value = float(m.get("ior", 1.5))
        g.inputs["Roughness"].default_value = 0.0 if t == "dielectric" else float(m.get("roughness", 0.3))
        shader = g.outputs["BSDF"]
    elif t != "emission":
        sys.exit("scene.py: material %s: type %r has no Cycles equivalent" % (name, t))
    e = m.get("cycles_emission")
    if e is not None and e["strength"] > 0:
        es = emission_shader(nt, e, m.get("two_sided", False))
        if shader is None:
            shader = es
        else:
            s = nt.nodes.new("ShaderNodeAddShader")
            nt.links.new(shader, s.inputs[0])
            nt.links.new(es, s.inputs[1])
            shader = s.outputs["Shader"]
    if shader is not None:
        nt.links.new(shader, out.inputs["Surface"])
    return mat  # no shader: no closure, a black absorber


def light_visibility(ob, camera):
    ob.visible_camera = camera
    for attr in ("visible_diffuse", "visible_glossy", "visible_transmission", "visible_volume_scatter"):
        if hasattr(ob, attr):
            setattr(ob, attr, True)


def light_cycles_settings(ld):
    ld.use_shadow = True
    if hasattr(ld, "cycles"):
        for attr, val in (("use_multiple_importance_sampling", True), ("cast_shadow", True),
                          ("max_bounces", 1024), ("is_portal", False)):
            if hasattr(ld.cycles, attr):
                setattr(ld.cycles, attr, val)


def add_area_light(name, rect, cycles, blocker_mat, blocker_offset):
    """Rectangle (v0, a, b) emitting towards n = a x b: an AREA light of the power and size the
    exporter worked out (Cycles 3.4: L = P / (4 A)) with a black quad just behind it, so it is
    opaque and one-sided."""
    v0, a, b = rect
    la, lb = norm(a), norm(b)
    n = unit(cross(a, b))
    x = scale(a, 1.0 / la)
    z = scale(n, -1.0)               # area lights emit along local -Z
    y = cross(z, x)
    centre = add(v0, scale(add(a, b), 0.5))
    ld = bpy.data.lights.new(name, "AREA")
    ld.shape = "RECTANGLE"
    ld.size, ld.size_y = cycles["size"], cycles["size_y"]
    ld.energy = cycles["energy"]
    ld.color = tuple(cycles["color"])
    if hasattr(ld, "spread"):
        ld.spread = math.pi
    light_cycles_settings(ld)
    ob = bpy.data.objects.new(name, ld)
    ob.matrix_world = Matrix(((x[0], y[0], z[0], centre[0]), (x[1], y[1], z[1], centre[1]),
                              (x[2], y[2], z[2], centre[2]), (0.0, 0.0, 0.0, 1.0)))
    link(ob)
    light_visibility(ob, True)
    off = scale(n, -blocker_offset)
    q = [add(v0, off), add(add(v0, a), off), add(add(add(v0, a), b), off), add(add(v0, b), off)]
    add_mesh(name + " (blocker)", q, [(0, 1, 2), (0, 2, 3)], blocker_mat)
    return ob


def add_point_light(name, l):
    """Point (and spot) lights: radius 0, of the power the exporter worked out (P = 4 pi I)."""
    spot = l["type"] == "spot"
    ld = bpy.data.lights.new(name, "SPOT" if spot else "POINT")
    ld.energy = l["cycles"]["energy"]
    ld.color = tuple(l["cycles"]["color"])
    ld.shadow_soft_size = 0.0
    if spot:
        ld.spot_size = math.radians(l["spot_size"])
        ld.spot_blend = float(l.get("spot_blend", 0.0))
        ld.show_cone = False
    light_cycles_settings(ld)
    ob = bpy.data.objects.new(name, ld)
    p = l["position"]
    if spot:
        z = scale(unit(l["direction"]), -1.0)  # spots shine along local -Z
        helper = (1.0, 0.0, 0.0) if abs(z[0]) < 0.9 else (0.0, 1.0, 0.0)
        x = unit(cross(helper, z))
        y = cross(z, x)
        ob.matrix_world = Matrix(((x[0], y[0], z[0], p[0]), (x[1], y[1], z[1], p[1]),
                                  (x[2], y[2], z[2], p[2]), (0.0, 0.0, 0.0, 1.0)))
    else:
        ob.location = tuple(p)
    link(ob)
    light_visibility(ob, False)  # a point light has no area to be seen
    return ob


def add_camera(cam, diag):
    eye, target, up = cam["eye"], cam["target"], cam.get("up", [0, 1, 0])
    f = unit(sub(target, eye))
    r = unit(cross(f, up))
    u = cross(r, f)
    cd = bpy.data.cameras.new("camera")
    cd.type = "PERSP"
    cd.sensor_fit = "VERTICAL"
    cd.angle = cam["cycles"]["angle"]
    cd.shift_x = cd.shift_y = 0.0
    cd.clip_start = 1e-6 * diag
    cd.clip_end = 100.0 * diag
    ob = link(bpy.data.objects.new("camera", cd))
    ob.matrix_world = Matrix(((r[0], u[0], -f[0], eye[0]), (r[1], u[1], -f[1], eye[1]),
                              (r[2], u[2], -f[2], eye[2]), (0.0, 0.0, 0.0, 1.0)))
    bpy.context.scene.camera = ob


def configure_render(scene, opts):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = opts["spp"]
    c.use_adaptive_sampling = False
    c.use_denoising = False
    if hasattr(c, "use_preview_denoising"):
        c.use_preview_denoising = False
    c.seed = opts["seed"]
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
    r = scene.render
    r.film_transparent = False
    r.threads_mode = "FIXED"
    r.threads = opts["threads"]
    r.resolution_x, r.resolution_y = EXPORT["width"], EXPORT["height"]
    r.resolution_percentage = 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.use_border = False
    r.dither_intensity = 0.0
    r.use_compositing = False
    r.use_sequencer = False
    r.use_motion_blur = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.view_settings.use_curve_mapping = False
    im = r.image_settings
    im.file_format = "OPEN_EXR"
    im.color_mode = "RGB"
    im.color_depth = "32"
    im.exr_codec = "ZIP"
    im.use_preview = False
    r.use_file_extension = False
    r.filepath = opts["out"]
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    env = EXPORT["environment"]
    emax = max(env)
    bg.inputs["Color"].default_value = rgba([e / emax for e in env] if emax > 0 else [0, 0, 0])
    bg.inputs["Strength"].default_value = emax
    if hasattr(world, "cycles"):
        world.cycles.sampling_method = "MANUAL" if emax > 0 else "NONE"
        if emax > 0:
            world.cycles.sample_map_resolution = 4  # constant: any map is exact
            world.cycles.max_bounces = 1024
    scene.world = world


def main():
    opts = parse_args()
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob, do_unlink=True)
    scene = bpy.context.scene
    mats = {name: build_material(name, m) for name, m in SCENE["materials"].items()}
    black, _, _ = new_material("__black_no_closure")
    diag = EXPORT["diagonal"]
    for s in SCENE["shapes"]:
        mat = mats[s["material"]]
        if s.get("area_light"):
            add_area_light(s["name"], (s["vertices"][0], sub(s["vertices"][1], s["vertices"][0]),
                                       sub(s["vertices"][3], s["vertices"][0])),
                           s["cycles"], black, 2e-5 * diag)
        elif s["type"] == "sphere" and (s.get("seen_from_inside") or
                                        SCENE["materials"][s["material"]]["type"] in ("dielectric", "rough-dielectric")):
            add_sphere_mesh(s["name"], s["centre"], s["radius"], mat)
        elif s["type"] == "sphere":
            add_sphere(s["name"], s["centre"], s["radius"], mat)
        else:
            add_mesh(s["name"], s["vertices"], s["triangles"], mat)
    for k, l in enumerate(SCENE.get("lights", [])):
        if l["type"] in ("point", "spot"):
            add_point_light("light%d" % k, l)
    add_camera(SCENE["camera"], diag)
    configure_render(scene, opts)
    print("scene.py: %dx%d, %d spp, seed %d, %d threads" % (EXPORT["width"], EXPORT["height"], opts["spp"],
                                                          opts["seed"], opts["threads"]))
    bpy.ops.render.render(write_still=True)
    print("scene.py: wrote", opts["out"])


main()
