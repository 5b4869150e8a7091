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


#: The camera looks at the world's bounding box from this direction (right, front, above) ...
CAMERA_DIRECTION = np.array([0.55, 0.75, 0.35])
#: ... from this many times the box's largest extent away (at least CAMERA_MIN_DISTANCE) [m].
CAMERA_DISTANCE_FACTOR = 1.6
CAMERA_MIN_DISTANCE = 0.25


def camera_pose(handles) -> tuple[np.ndarray, np.ndarray]:
    """(position, target) of a camera framing the world: the target is the centre of the box of
    the bodies' origins and the object at the default pose, the camera along
    :data:`CAMERA_DIRECTION` at :data:`CAMERA_DISTANCE_FACTOR` times its largest extent."""
    from drake_coop.plant.directives_world import world_bounding_box

    lo, hi = world_bounding_box(handles)
    target = 0.5 * (lo + hi)
    d = max(CAMERA_MIN_DISTANCE, CAMERA_DISTANCE_FACTOR * float(np.max(hi - lo)))
    u = CAMERA_DIRECTION / np.linalg.norm(CAMERA_DIRECTION)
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


def add_force_arrows(meshcat: Meshcat, times, contact_points, forces, names, scale: float) -> None:
    """Records arrows for the grasp forces into the active recording.

    Args:
        times: sample times [s], shape (N,).
        contact_points: contact positions in the world [m], shape (N, k, 3).
        forces: force applied on the object per contact [N], shape (N, k, 3).
        names: k contact names.
        scale: arrow length per newton [m/N].
    """
    for name in names:
        root = f"/grasp_forces/{name}"
        meshcat.SetObject(f"{root}/shaft", Cylinder(ARROW_RADIUS, 1.0), ARROW_RGBA)
        meshcat.SetObject(
            f"{root}/head",
            MeshcatCone(HEAD_LENGTH, 2.5 * ARROW_RADIUS, 2.5 * ARROW_RADIUS),
            ARROW_RGBA,
        )
    for t, P, F in zip(times, contact_points, forces):
        for i, name in enumerate(names):
            root = f"/grasp_forces/{name}"
            X, n = _arrow_pose(P[i], F[i])
            L = max(n * scale, 1e-4)
            meshcat.SetTransform(root, X, float(t))
            meshcat.SetTransform(f"{root}/shaft", RigidTransform([0.0, 0.0, L / 2]), float(t))
            meshcat.SetProperty(f"{root}/shaft", "scale", [1.0, 1.0, L], float(t))
            # MeshcatCone's apex is at its origin and it opens along +z: flip it to point along +z.
            meshcat.SetTransform(
                f"{root}/head",
                RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, L + HEAD_LENGTH]),
                float(t),
            )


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
    for i in range(k):
        meshcat.SetObject(
            f"/friction_cones/{i}", MeshcatCone(height, mu * height, mu * height), CONE_RGBA
        )
    for t, P, N, C in zip(times, contact_points, normals, in_contact):
        for i in range(k):
            path = f"/friction_cones/{i}"
            visible = bool(C[i] > 0.5) and float(np.linalg.norm(N[i])) > 0.5
            meshcat.SetProperty(path, "visible", visible, float(t))
            if visible:
                R = RotationMatrix.MakeFromOneVector(-np.asarray(N[i], float), 2)
                meshcat.SetTransform(path, RigidTransform(R, P[i]), float(t))
