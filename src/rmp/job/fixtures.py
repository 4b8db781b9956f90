"""Static objects (role ``StaticObject``) of a cell or a job: the table, fixtures, clamps.

Each is named by its ``Name`` and is either a box (``Frame`` = the centre of its top face,
``Size`` x, y, z: the box hangs below the frame) or a mesh (an ``ExternalDataReference`` to an
STL, ``ModelUnit`` as for the workpiece, ``Frame`` places the STL's own frame). A cell's
``Frame`` is in the cell world; a job's (elements with role StaticObject anywhere in the job)
in the workpiece frame, so clamps move with the workpiece.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.io import caex
from rmp.io.safexml import resolve_ref
from rmp.job.frames import frame_pose
from rmp.job.model import StaticObject
from rmp.product.stl import load_stl

STL_MIMES = ("model/stl", "model/x.stl-binary", "model/x.stl-ascii", "application/sla")


def read_static_object(el, p: Path, root: Path) -> StaticObject:
    """One StaticObject element of file ``p`` (STL references resolved inside ``root``)."""
    name = el.get("Name") or "object"
    T = frame_pose(el, p)
    T = np.eye(4) if T is None else T
    refs = caex.external_refs(el, p)
    if refs:
        ref = caex.one_external_ref(el, p, STL_MIMES)
        stl = resolve_ref(ref.uri, base_dir=p.parent, root=root, source=p, what="fixture STL")
        unit = caex.attr_str(el, "ModelUnit", p, default="mm")
        mesh = load_stl(stl, unit)
        return StaticObject(name, T, None, np.asarray(mesh.vertices), np.asarray(mesh.faces))
    size = caex.vector_attr(el, "Size", "length", p)
    if size is None or np.any(size <= 0):
        raise InputError(f"static object '{name}' needs a positive Size (x, y, z) or an STL", p)
    return StaticObject(name, T, np.asarray(size, float))


def read_static_objects(parent, p: Path, root: Path) -> tuple[StaticObject, ...]:
    """Every StaticObject below ``parent``, in document order, names unique."""
    out = tuple(
        read_static_object(el, p, root) for el in caex.descendants_with_role(parent, "StaticObject")
    )
    names = [o.name for o in out]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise InputError(f"two static objects are named '{dup}'", p)
    return out


def placed(obj: StaticObject, T_world_frame: np.ndarray) -> StaticObject:
    """The object with its frame given in ``T_world_frame`` moved into the world."""
    return StaticObject(
        obj.name, T_world_frame @ obj.T_world_object, obj.size_mm, obj.vertices, obj.faces
    )
