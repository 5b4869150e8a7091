"""Meshcat replay: the arms, the object and arrows for the grasp forces, as a static HTML file.

Drake's Meshcat records the MeshcatVisualizer frames during the simulation; the force arrows
are added afterwards from the logged grasp forces, frame by frame, into the same recording
(``SetTransform``/``SetProperty`` with ``time_in_recording``), then ``StaticHtml()`` gives a
self-contained replay.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import (
    Cylinder,
    Meshcat,
    MeshcatCone,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
)
from pydrake.math import RigidTransform, RotationMatrix

#: Colour of the grasp-force arrows (yellow), distinct from the arms and the object.
ARROW_RGBA = Rgba(1.0, 0.85, 0.1, 1.0)
ARROW_RADIUS = 0.006  # [m]
HEAD_LENGTH = 0.03  # [m]


#: The camera looks at the world from its front (from the arms' bases towards the object),
#: turned this much about the vertical for a three-quarter view [rad] ...
CAMERA_AZIMUTH_RAD = np.deg2rad(30.0)
#: ... from this elevation above the horizontal [rad] (a planar world, whose object moves in
#: the horizontal plane, from CAMERA_PLANAR_ELEVATION_RAD) ...
CAMERA_ELEVATION_RAD = np.deg2rad(25.0)
CAMERA_PLANAR_ELEVATION_RAD = np.deg2rad(60.0)
#: ... from this many times the box's largest extent away (at least CAMERA_MIN_DISTANCE) [m].
CAMERA_DISTANCE_FACTOR = 1.6
CAMERA_MIN_DISTANCE = 0.25
#: Fallback front when the world gives none (no arms, the object above their bases).
CAMERA_DEFAULT_FRONT = np.array([1.0, 0.0])


def world_front(handles) -> np.ndarray:
    """The world's front, a horizontal unit vector (x, y): from the arms' bases' centroid
    towards the object at the default pose; when the object sits over the centroid (arms
    facing each other around it), perpendicular to the line through the bases, on the +x side
    (else +y). Read from the world's structure: each arm's base is the parent body of its
    first joint."""
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    bases = []
    for sl in handles.arms.values():
        joints = handles.arm_joints[sl]
        if joints:
            bases.append(plant.EvalBodyPoseInWorld(ctx, joints[0].parent_body()).translation())
    if not bases:
        return CAMERA_DEFAULT_FRONT.copy()
    B = np.array(bases)[:, :2]
    p_obj = plant.EvalBodyPoseInWorld(ctx, handles.object_body).translation()[:2]
    spread = float(np.max(np.ptp(B, axis=0))) if len(B) > 1 else 0.0
    front = p_obj - B.mean(axis=0)
    if np.linalg.norm(front) > 0.1 * max(spread, 1e-3):
        return front / np.linalg.norm(front)
    if spread <= 1e-9:
        return CAMERA_DEFAULT_FRONT.copy()
    line = B[np.argmax(np.linalg.norm(B - B[0], axis=1))] - B[0]
    perp = np.array([-line[1], line[0]]) / np.linalg.norm(line)
    key = perp[0] if abs(perp[0]) > 1e-9 else perp[1]
    return perp if key > 0 else -perp


def camera_pose(handles) -> tuple[np.ndarray, np.ndarray]:
    """(position, target) of a camera facing the robot: the target is the centre of the box of
    the bodies' origins and the object at the default pose; the camera stands in front of the
    world (:func:`world_front`), turned by :data:`CAMERA_AZIMUTH_RAD`, raised by
    :data:`CAMERA_ELEVATION_RAD`, at :data:`CAMERA_DISTANCE_FACTOR` times the box's largest
    extent."""
    from drake_coop.plant.directives_world import world_bounding_box

    lo, hi = world_bounding_box(handles)
    target = 0.5 * (lo + hi)
    d = max(CAMERA_MIN_DISTANCE, CAMERA_DISTANCE_FACTOR * float(np.max(hi - lo)))
    f = world_front(handles)
    c, s = np.cos(CAMERA_AZIMUTH_RAD), np.sin(CAMERA_AZIMUTH_RAD)
    h = np.array([c * f[0] - s * f[1], s * f[0] + c * f[1]])
    el = CAMERA_PLANAR_ELEVATION_RAD if handles.planar else CAMERA_ELEVATION_RAD
    u = np.r_[np.cos(el) * h, np.sin(el)]
    return target + d * u, target


def check_meshcat_port(port) -> int:
    """``port`` if it is an integer in 0..65535 (0: any free port).

    Raises:
        ConfigError: anything else, naming ``--meshcat-port``.
    """
    from drake_coop.errors import ConfigError

    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ConfigError(
            f"--meshcat-port: expected a TCP port 1..65535 (0: any free port), got {port!r}"
        )
    return port


def start_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server on localhost (works offline).

    Args:
        port: the HTTP port; None (default) takes Drake's default, the first free port from
            7000 up to 7999; 0 asks the OS for an ephemeral port.

    Raises:
        ConfigError: a port outside 0..65535 (or not an integer), or one already in use.
    """
    from drake_coop.errors import ConfigError

    params = MeshcatParams(host="localhost")
    if port is not None:
        params.port = check_meshcat_port(port)
    try:
        return Meshcat(params)
    except RuntimeError as err:  # Drake: "Meshcat failed to open a websocket port."
        where = f"port {port}" if port else "a free port in 7000..7999"
        raise ConfigError(
            f"--meshcat-port: Meshcat could not listen on {where} (in use by another process?): "
            f"{str(err).strip()}"
        ) from None


def set_scene(meshcat: Meshcat, handles) -> None:
    """Hides the grid and axes (a world may hang below z = 0) and points the camera at the
    world's bounding box (:func:`camera_pose`)."""
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)
    position, target = camera_pose(handles)
    meshcat.SetCameraPose(np.array(position, dtype=float), np.array(target, dtype=float))


def add_visualizer(builder, scene_graph, meshcat: Meshcat, frame_rate: float):
    """Adds a MeshcatVisualizer publishing at ``frame_rate`` [1/s]."""
    params = MeshcatVisualizerParams()
    params.publish_period = 1.0 / frame_rate
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)


def _arrow_pose(p, f):
    n = float(np.linalg.norm(f))
    if n < 1e-12:
        return RigidTransform(p), 0.0
    z = f / n
    # Rotation taking +z to the force direction.
    return RigidTransform(RotationMatrix.MakeFromOneVector(z, 2), p), n


def add_force_arrow_objects(meshcat: Meshcat, names) -> None:
    """Creates one arrow (shaft and head) per contact under ``/grasp_forces/<name>``."""
    for name in names:
        root = f"/grasp_forces/{name}"
        meshcat.SetObject(f"{root}/shaft", Cylinder(ARROW_RADIUS, 1.0), ARROW_RGBA)
        meshcat.SetObject(
            f"{root}/head",
            MeshcatCone(HEAD_LENGTH, 2.5 * ARROW_RADIUS, 2.5 * ARROW_RADIUS),
            ARROW_RGBA,
        )


def set_force_arrows(meshcat: Meshcat, points, forces, names, scale: float, time=None) -> None:
    """Places the arrows of :func:`add_force_arrow_objects` for one sample: at ``points``
    (k, 3) [m] along ``forces`` (k, 3) [N], ``scale`` [m/N]; into the recording at ``time``
    [s], or live when ``time`` is None."""
    t = None if time is None else float(time)
    for i, name in enumerate(names):
        root = f"/grasp_forces/{name}"
        X, n = _arrow_pose(points[i], forces[i])
        L = max(n * scale, 1e-4)
        meshcat.SetTransform(root, X, t)
        meshcat.SetTransform(f"{root}/shaft", RigidTransform([0.0, 0.0, L / 2]), t)
        meshcat.SetProperty(f"{root}/shaft", "scale", [1.0, 1.0, L], t)
        # MeshcatCone's apex is at its origin and it opens along +z: flip it to point along +z.
        meshcat.SetTransform(
            f"{root}/head",
            RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, L + HEAD_LENGTH]),
            t,
        )


def add_force_arrows(meshcat: Meshcat, times, contact_points, forces, names, scale: float) -> None:
    """Records arrows for the grasp forces into the active recording.

    Args:
        times: sample times [s], shape (N,).
        contact_points: contact positions in the world [m], shape (N, k, 3).
        forces: force applied on the object per contact [N], shape (N, k, 3).
        names: k contact names.
        scale: arrow length per newton [m/N].
    """
    add_force_arrow_objects(meshcat, names)
    for t, P, F in zip(times, contact_points, forces):
        set_force_arrows(meshcat, P, F, names, scale, t)


CONE_RGBA = Rgba(0.2, 0.8, 0.3, 0.35)


def add_friction_cones(
    meshcat: Meshcat, times, contact_points, normals, in_contact, mu: float, height: float
) -> None:
    """Records each contact's friction cone into the active recording: apex at the contact,
    axis along the inward normal −n (where the force on the object must point), half-angle
    atan μ. A grasp force arrow inside its cone is a contact that does not slip. A cone is
    hidden while its contact is lost.

    Args:
        times: sample times [s], shape (N,).
        contact_points: contact positions [m], shape (N, k, 3).
        normals: the object's outward normals, shape (N, k, 3) (zero rows while lost).
        in_contact: shape (N, k), 1 while in contact.
        mu: the friction coefficient. height: the cones' height [m].
    """
    k = np.shape(contact_points)[1]
    add_friction_cone_objects(meshcat, k, mu, height)
    for t, P, N, C in zip(times, contact_points, normals, in_contact):
        set_friction_cones(meshcat, P, N, C, t)


def add_friction_cone_objects(meshcat: Meshcat, k: int, mu: float, height: float) -> None:
    """Creates ``k`` friction cones (half-angle atan ``mu``, ``height`` [m])."""
    for i in range(k):
        meshcat.SetObject(
            f"/friction_cones/{i}", MeshcatCone(height, mu * height, mu * height), CONE_RGBA
        )


def set_friction_cones(meshcat: Meshcat, points, normals, in_contact, time=None) -> None:
    """Places the cones of :func:`add_friction_cone_objects` for one sample (points and
    outward normals (k, 3), in-contact flags (k,)); into the recording at ``time`` [s], or
    live when ``time`` is None."""
    t = None if time is None else float(time)
    for i in range(len(points)):
        path = f"/friction_cones/{i}"
        visible = bool(in_contact[i] > 0.5) and float(np.linalg.norm(normals[i])) > 0.5
        meshcat.SetProperty(path, "visible", visible, t)
        if visible:
            R = RotationMatrix.MakeFromOneVector(-np.asarray(normals[i], float), 2)
            meshcat.SetTransform(path, RigidTransform(R, points[i]), t)
