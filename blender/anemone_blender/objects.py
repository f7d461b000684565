"""Blender objects for a Session: one mesh per fiber group, the terrain, the rocks, the fish and
an empty per singularity; and the per-frame sync between them and the simulation.

Every object the add-on makes carries custom properties that say what it is, so that a saved
.blend finds its simulation again: "anemone_group" (a fiber group's name), "anemone_carrier" and
"anemone_singularity" (indices into the scene's carriers and singularities).
"""

import math

import bpy
import numpy as np
from mathutils import Matrix, Vector

import anemone

# How far a singularity's gizmo reaches: the sphere where its speed has fallen to a tenth of
# Phi_max, |Phi| / (|Phi| / Phi_max + d^2) = Phi_max / 10, i.e. d = 3 sqrt(|Phi| / Phi_max).
REACH_FACTOR = 3.0


def _mesh(name, positions, triangles, colours=None):
    """A Blender mesh from arrays, in bulk (foreach_set), smooth shaded."""
    mesh = bpy.data.meshes.new(name)
    n, t = len(positions), len(triangles)
    mesh.vertices.add(n)
    mesh.vertices.foreach_set("co", np.ascontiguousarray(positions, dtype=np.float32).ravel())
    mesh.loops.add(3 * t)
    mesh.loops.foreach_set("vertex_index", np.ascontiguousarray(triangles, dtype=np.int32).ravel())
    mesh.polygons.add(t)
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * t, 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(t, 3, dtype=np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(t, dtype=bool))
    if colours is not None:
        rgba = np.ones((n, 4), dtype=np.float32)
        rgba[:, :3] = colours
        attribute = mesh.color_attributes.new("Col", "FLOAT_COLOR", "POINT")
        attribute.data.foreach_set("color", rgba.ravel())
    mesh.update()
    return mesh


def _material(name, colours):
    """A material whose base colour is the mesh's vertex colours (the species' look)."""
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes = material.node_tree.nodes
    bsdf = nodes.get("Principled BSDF")
    attribute = nodes.new("ShaderNodeVertexColor")
    attribute.layer_name = "Col"
    material.node_tree.links.new(attribute.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.6
    mean = np.asarray(colours, dtype=np.float64).mean(axis=0) if len(colours) else (0.5,) * 3
    material.diffuse_color = (*[float(c) for c in mean], 1.0)  # the viewport's solid colour
    return material


def _object(name, data, collection, **properties):
    obj = bpy.data.objects.new(name, data)
    collection.objects.link(obj)
    for key, value in properties.items():
        obj[key] = value
    return obj


def _with_material(obj, colours):
    obj.data.materials.append(_material(obj.name, colours))
    return obj


def pose_matrix(pose):
    """A carrier's frame (forward, left, up, position) as a Blender matrix."""
    f, l, u, p = (Vector(pose[k]) for k in ("forward", "left", "up", "position"))
    return Matrix(((f.x, l.x, u.x, p.x), (f.y, l.y, u.y, p.y), (f.z, l.z, u.z, p.z),
                   (0.0, 0.0, 0.0, 1.0)))


def reach(phi, phi_max):
    return REACH_FACTOR * math.sqrt(abs(phi) / max(phi_max, 1e-30))


def build(session, collection):
    """Every object of the scene, linked into `collection`; the fiber meshes in their shape now."""
    world, skin = session.world, session.skin
    colours = skin.colours
    for group in session.groups:
        mesh = _mesh(group.name, session.group_positions(group), group.triangles,
                     colours[group.vertex_index])
        obj = _object(group.name, mesh, collection, anemone_group=group.name,
                      stiffness=group.stiffness)
        _with_material(obj, colours[group.vertex_index])
    terrain = anemone.terrain_mesh(world)
    if terrain is not None:
        _with_material(_object("terrain", _mesh("terrain", terrain["positions"],
                                                terrain["triangles"], terrain["colours"]),
                               collection), terrain["colours"])
    for i, rock in enumerate(anemone.rock_meshes(world)):
        _with_material(_object("rock.%d" % i, _mesh("rock.%d" % i, rock["positions"],
                                                    rock["triangles"], rock["colours"]),
                               collection), rock["colours"])
    field = world.field
    carriers = []
    for i, name in enumerate(field.carrier_names):
        fish = anemone.fish_mesh(world, i)
        data = None if fish is None else _mesh(name, fish["positions"], fish["triangles"],
                                               fish["colours"])
        obj = _object(name, data, collection, anemone_carrier=i)
        if fish is not None:
            _with_material(obj, fish["colours"])
        obj.matrix_world = pose_matrix(field.carrier_pose(i, 0.0))
        carriers.append(obj)
    for i in range(len(field.singularity_names)):
        s = field.singularity(i, 0.0)
        empty = _object(s["name"], None, collection, anemone_singularity=i, kind=s["kind"],
                        phi=s["phi"], phi_max=s["phi_max"], axis=s["axis"])
        if s["kind"] == "directional":
            empty.empty_display_type = "SINGLE_ARROW"
            empty.rotation_mode = "QUATERNION"
            empty.rotation_quaternion = Vector(s["axis"]).to_track_quat("Z", "Y")
        else:
            empty.empty_display_type = "SPHERE"
            empty.empty_display_size = reach(s["phi"], s["phi_max"])
        if s["carrier"] >= 0:
            empty.parent = carriers[s["carrier"]]
            empty.matrix_parent_inverse = Matrix.Identity(4)
        empty.location = s["center"]
    add_camera(session, collection)
    add_water(bpy.context.scene)


# The colour of open water, linear RGB: what the renderers show behind the scene.
WATER = (0.015, 0.07, 0.1)


def add_water(scene):
    """A world the colour of open water, for Workbench (its colour) and EEVEE/Cycles (its
    background node)."""
    world = bpy.data.worlds.new("anemone water")
    world.color = WATER
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*WATER, 1.0)
    scene.world = world


def add_camera(session, collection):
    camera = session.scene.camera
    if camera is None:
        return
    data = bpy.data.cameras.new("camera")
    data.sensor_fit = "VERTICAL"
    data.angle = math.radians(camera["fov"])
    data.clip_end = 1e4
    obj = _object("camera", data, collection)
    position = Vector(camera["position"])
    obj.location = position
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = (Vector(camera["target"]) - position).to_track_quat("-Z", "Y")
    bpy.context.scene.camera = obj


# -- the per-frame sync ------------------------------------------------------------------------

def _location_curves(obj):
    action = obj.animation_data.action if obj.animation_data else None
    if action is None:
        return None
    curves = [action.fcurves.find("location", index=i) for i in range(3)]
    return curves if any(curves) else None


def location_at(obj, frame, curves):
    """The object's (local) location at `frame` from its keys, without changing the frame."""
    return [c.evaluate(frame) if c else obj.location[i] for i, c in enumerate(curves)]


class Driver:
    """An object that an artist keyed: its location drives a singularity or a carrier."""

    def __init__(self, obj, curves):
        self.obj, self.curves = obj, curves
        self.singularity = obj.get("anemone_singularity")
        self.carrier = obj.get("anemone_carrier")

    def apply(self, field, t0, t1, frame):
        points = np.array([location_at(self.obj, frame, self.curves),
                           location_at(self.obj, frame + 1, self.curves)])
        if self.singularity is not None:
            field.set_center_path(self.singularity, [t0, t1], points)
        else:
            field.set_carrier_path(self.carrier, [t0, t1], points)


def session_objects(collection):
    """The add-on's objects in a collection, by what they are."""
    groups, carriers, singularities = {}, {}, {}
    for obj in collection.all_objects:
        if "anemone_group" in obj:
            groups[obj["anemone_group"]] = obj
        elif "anemone_carrier" in obj:
            carriers[obj["anemone_carrier"]] = obj
        elif "anemone_singularity" in obj:
            singularities[obj["anemone_singularity"]] = obj
    return groups, carriers, singularities


def drivers(collection):
    """Every keyed carrier and singularity object of a collection."""
    _, carriers, singularities = session_objects(collection)
    found = []
    for obj in list(carriers.values()) + list(singularities.values()):
        curves = _location_curves(obj)
        if curves:
            found.append(Driver(obj, curves))
    return found


def read_edits(session, collection):
    """Phi, Phi_max and K as the panel shows them, into the simulation (next frame on)."""
    groups, _, singularities = session_objects(collection)
    for index, obj in singularities.items():
        for what in ("phi", "phi_max"):
            if what in obj:
                original = session.world.field.singularity(index, 0.0)[what]
                value = float(obj[what])
                if value != original or (index, what) in session.overrides:
                    session.set_singularity_value(index, what, value)
    for group in session.groups:
        obj = groups.get(group.name)
        if obj is not None and "stiffness" in obj:
            session.set_group_stiffness(group, float(obj["stiffness"]))


def write_shape(session, collection):
    """The simulation now, into the objects: fiber vertices in bulk, fish and the singularities
    that follow their scene tracks."""
    groups, carriers, singularities = session_objects(collection)
    for group in session.groups:
        obj = groups.get(group.name)
        if obj is None or obj.data is None:
            continue
        obj.data.vertices.foreach_set("co", session.group_positions(group).ravel())
        obj.data.update()
    field, t = session.world.field, session.world.time
    for index, obj in carriers.items():
        pose = pose_matrix(field.carrier_pose(index, t))
        if _location_curves(obj):
            obj.rotation_mode = "XYZ"
            obj.rotation_euler = pose.to_euler()
        else:
            obj.matrix_world = pose
    for index, obj in singularities.items():
        s = field.singularity(index, t)
        if s["animated"] and not _location_curves(obj):
            obj.location = s["center"]
