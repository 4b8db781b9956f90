"""Robot and end-effector files (TOML): reading with one-line errors for every bad field.

Field names in messages are the TOML paths, e.g. ``chain.joint_axes[2]`` or
``links[1].mass_kg``. The file formats are described in ``docs/robot-model.md``.
"""

from __future__ import annotations

import math
import tomllib
from os import PathLike
from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.resource.robot import EndEffector, JointCompliance, Robot
from rmp.resource.rotations import pose_from_xyzabc
from rmp.tolerances import FILE_ORTHONORMAL_TOL

#: Robot and tool files are small; anything larger is not one.
MAX_FILE_BYTES = 1 << 20
#: Largest magnitude of any number in a robot or tool file: beyond it a value is garbage (a
#: typo, a wrong unit) and the statics and compliance numerics would overflow.
MAX_ABS_VALUE = 1e9

_COMPLIANCE_KEYS = ("s_a", "s_b", "s_c", "s_d", "s_e", "s_f", "s_g", "s_h", "s_min", "s_max")
#: Torque units accepted in ``[compliance] torque_unit`` and their size in N·mm.
TORQUE_UNITS = {"N*mm": 1.0, "N*m": 1000.0}
#: Deflection units accepted in ``[compliance] deflection_unit`` and their size in degrees.
DEFLECTION_UNITS = {"deg": 1.0, "rad": 180.0 / math.pi}


class _Fields:
    """Typed access to a parsed TOML table; every problem raises ``InputError(field: ...)``."""

    def __init__(self, path: str | PathLike):
        self.path = path

    def fail(self, field: str, what: str):
        raise InputError(f"{field}: {what}", self.path)

    def get(self, table: dict, key: str, where: str = ""):
        field = f"{where}{key}"
        if not isinstance(table, dict):
            self.fail(where.rstrip("."), "expected a table")
        if key not in table:
            self.fail(field, "missing")
        return table[key], field

    def table(self, table: dict, key: str, where: str = "") -> tuple[dict, str]:
        value, field = self.get(table, key, where)
        if not isinstance(value, dict):
            self.fail(field, f"expected a table, got {_kind(value)}")
        return value, field + "."

    def string(self, table: dict, key: str, where: str = "") -> str:
        value, field = self.get(table, key, where)
        if not isinstance(value, str) or not value.strip():
            self.fail(field, f"expected a non-empty string, got {_kind(value)}")
        return value.strip()

    def number_value(self, value, field: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(field, f"expected a number, got {_kind(value)}")
        if isinstance(value, float) and not math.isfinite(value):
            self.fail(field, "expected a finite number")
        if abs(value) > MAX_ABS_VALUE:  # before float(): a TOML integer may have any size
            self.fail(field, f"beyond the largest accepted magnitude {MAX_ABS_VALUE:g}")
        return float(value)

    def number(self, table: dict, key: str, where: str = "") -> float:
        value, field = self.get(table, key, where)
        return self.number_value(value, field)

    def array_value(self, value, field: str, shape: tuple[int, ...]) -> np.ndarray:
        if len(shape) == 0:
            return np.array(self.number_value(value, field))
        if not isinstance(value, list):
            self.fail(
                field, f"expected a list of {shape[0]} {_what(shape[1:])}, got {_kind(value)}"
            )
        if len(value) != shape[0]:
            self.fail(field, f"expected {shape[0]} {_what(shape[1:])}, got {len(value)}")
        return np.array(
            [self.array_value(v, f"{field}[{i}]", shape[1:]) for i, v in enumerate(value)]
        )

    def array(self, table: dict, key: str, shape: tuple[int, ...], where: str = "") -> np.ndarray:
        value, field = self.get(table, key, where)
        return self.array_value(value, field, shape)

    def names(self, table: dict, key: str, n: int, where: str = "") -> tuple[str, ...]:
        value, field = self.get(table, key, where)
        if not isinstance(value, list) or len(value) != n:
            self.fail(field, f"expected a list of {n} strings")
        for i, v in enumerate(value):
            if not isinstance(v, str) or not v.strip():
                self.fail(f"{field}[{i}]", f"expected a non-empty string, got {_kind(v)}")
        return tuple(v.strip() for v in value)


def _kind(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return f"the string {value[:20]!r}"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


def _what(shape: tuple[int, ...]) -> str:
    if not shape:
        return "numbers"
    return "lists of " + " × ".join(str(s) for s in shape) + " numbers"


def read_toml(path: str | PathLike) -> dict:
    """Parse a TOML file; unreadable, oversized or malformed files raise :class:`InputError`."""
    p = Path(path)
    too_large = f"file is larger than the {MAX_FILE_BYTES / (1 << 20):g} MiB limit"
    try:
        if p.exists() and not p.is_file():  # never open a FIFO or a device
            raise InputError("not a regular file", path)
        if p.exists() and p.stat().st_size > MAX_FILE_BYTES:
            raise InputError(too_large, path)
        with p.open("rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read the file ({exc.strerror or exc})", path) from None
    if len(data) > MAX_FILE_BYTES:
        raise InputError(too_large, path)
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError("not UTF-8 text", path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", path) from None


def _unit_vectors(f: _Fields, vectors: np.ndarray, field: str) -> np.ndarray:
    norms = np.linalg.norm(vectors, axis=-1)
    for i, n in enumerate(np.atleast_1d(norms)):
        if abs(n - 1.0) > FILE_ORTHONORMAL_TOL:
            f.fail(
                f"{field}[{i}]" if vectors.ndim > 1 else field, f"not a unit vector (norm {n:.6g})"
            )
    return vectors / norms[..., None]


def _check_rotation(f: _Fields, r: np.ndarray, field: str) -> None:
    if np.max(np.abs(r @ r.T - np.eye(3))) > FILE_ORTHONORMAL_TOL or np.linalg.det(r) < 0:
        f.fail(field, "not a proper rotation matrix (orthonormal rows, determinant +1)")


def _compliance(f: _Fields, doc: dict) -> JointCompliance:
    table, where = f.table(doc, "compliance")
    torque_unit = f.string(table, "torque_unit", where)
    if torque_unit not in TORQUE_UNITS:
        f.fail(
            where + "torque_unit", f"expected one of {', '.join(TORQUE_UNITS)}, got {torque_unit!r}"
        )
    deflection_unit = f.string(table, "deflection_unit", where)
    if deflection_unit not in DEFLECTION_UNITS:
        f.fail(
            where + "deflection_unit",
            f"expected one of {', '.join(DEFLECTION_UNITS)}, got {deflection_unit!r}",
        )
    v = {k: f.array(table, k, (6,), where) for k in _COMPLIANCE_KEYS}
    bad = np.nonzero(v["s_min"] > v["s_max"])[0]
    if bad.size:
        f.fail(where + "s_min", f"greater than s_max for joint {bad[0] + 1}")
    # Convert to torque in N·mm and deflection in degrees: δq_deg = k_d · f(τ_Nmm / k_t).
    k_t = TORQUE_UNITS[torque_unit]
    k_d = DEFLECTION_UNITS[deflection_unit]
    return JointCompliance(
        s_a=v["s_a"] * k_d / k_t,
        s_b=v["s_b"] * k_d,
        s_c=v["s_c"] * k_d / k_t,
        s_d=v["s_d"] * k_d,
        s_e=v["s_e"] * k_d / k_t**3,
        s_f=v["s_f"] * k_d / k_t**2,
        s_g=v["s_g"] * k_d / k_t,
        s_h=v["s_h"] * k_d,
        s_min=v["s_min"] * k_t,
        s_max=v["s_max"] * k_t,
    )


def _links(f: _Fields, doc: dict) -> tuple[np.ndarray, np.ndarray]:
    value, field = f.get(doc, "links")
    if not isinstance(value, list) or len(value) != 6:
        f.fail(field, "expected 6 [[links]] tables, one per joint")
    masses = np.zeros(6)
    coms = np.zeros((6, 3))
    for i, link in enumerate(value):
        where = f"links[{i}]."
        if not isinstance(link, dict):
            f.fail(f"links[{i}]", "expected a table")
        masses[i] = f.number(link, "mass_kg", where)
        if masses[i] < 0:
            f.fail(where + "mass_kg", "must not be negative")
        com = f.array(link, "com_mm", (3,), where)
        x = _unit_vectors(f, f.array(link, "com_frame_x", (3,), where), where + "com_frame_x")
        z = _unit_vectors(f, f.array(link, "com_frame_z", (3,), where), where + "com_frame_z")
        if abs(x @ z) > FILE_ORTHONORMAL_TOL:
            f.fail(where + "com_frame_x", "not perpendicular to com_frame_z")
        origin = f.array(link, "com_frame_origin_mm", (3,), where)
        frame = np.column_stack([x, np.cross(z, x), z])
        coms[i] = origin + frame @ com
    return masses, coms


def _joints(f: _Fields, doc: dict):
    """Joint limits, speeds and HOME (degrees) and the joint names of the ``[joints]`` table."""
    joints, jw = f.table(doc, "joints")
    names = f.names(joints, "names", 6, jw)
    q_min = f.array(joints, "min_deg", (6,), jw)
    q_max = f.array(joints, "max_deg", (6,), jw)
    speed = f.array(joints, "max_speed_deg_s", (6,), jw)
    home = f.array(joints, "home_deg", (6,), jw)
    for i in range(6):
        if not q_min[i] < q_max[i]:
            f.fail(f"{jw}min_deg[{i}]", f"must be below max_deg[{i}]")
        if not speed[i] > 0:
            f.fail(f"{jw}max_speed_deg_s[{i}]", "must be positive")
        if not q_min[i] <= home[i] <= q_max[i]:
            f.fail(f"{jw}home_deg[{i}]", "outside the joint limits")
    return q_min, q_max, speed, home, names


def load_robot(path: str | PathLike) -> Robot:
    """Read a robot file (TOML, format in ``docs/robot-model.md``).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    Robot

    Raises
    ------
    InputError
        ``<field>: <what is wrong>`` for a missing, non-numeric or wrongly shaped field, a chain
        that is not an OPW-type 6R arm with a spherical wrist, or an unreadable file.
    """
    f = _Fields(path)
    doc = read_toml(path)
    name = f.string(doc, "name")
    chain, cw = f.table(doc, "chain")
    origins = f.array(chain, "joint_origins_mm", (6, 3), cw)
    axes = _unit_vectors(f, f.array(chain, "joint_axes", (6, 3), cw), cw + "joint_axes")
    flange = f.array(chain, "flange_rotation", (3, 3), cw)
    _check_rotation(f, flange, cw + "flange_rotation")

    q_min, q_max, speed, home, names = _joints(f, doc)
    masses, coms = _links(f, doc)
    compliance = _compliance(f, doc)
    try:
        return Robot(
            name=name,
            joint_origins_mm=origins,
            joint_axes=axes,
            flange_rotation=flange,
            q_min=np.deg2rad(q_min),
            q_max=np.deg2rad(q_max),
            qdot_max=np.deg2rad(speed),
            home=np.deg2rad(home),
            link_mass_kg=masses,
            link_com_mm=coms,
            compliance=compliance,
            joint_names=names,
        )
    except InputError as exc:  # chain structure
        raise InputError(exc.message, path) from None


def load_end_effector(path: str | PathLike) -> EndEffector:
    """Read an end-effector file (TOML, format in ``docs/robot-model.md``).

    Returns
    -------
    EndEffector

    Raises
    ------
    InputError
        ``<field>: <what is wrong>`` for a missing, non-numeric or wrongly shaped field.
    """
    f = _Fields(path)
    doc = read_toml(path)
    name = f.string(doc, "name")
    mass = f.number(doc, "mass_kg")
    if mass < 0:
        f.fail("mass_kg", "must not be negative")
    com = f.array(doc, "com_mm", (3,))
    tcp, tw = f.table(doc, "tcp")
    xyzabc = np.array([f.number(tcp, k, tw) for k in ("x", "y", "z", "a", "b", "c")])
    inertia = None
    if "inertia_kg_m2" in doc:
        inertia = f.array(doc, "inertia_kg_m2", (3,))
        if np.any(inertia < 0):
            f.fail("inertia_kg_m2", "principal moments must not be negative")
    abc = f.array(doc, "inertia_abc_deg", (3,)) if "inertia_abc_deg" in doc else np.zeros(3)
    return EndEffector(
        name=name,
        mass_kg=mass,
        com_mm=com,
        T_flange_tcp=pose_from_xyzabc(xyzabc),
        inertia_kg_m2=inertia,
        inertia_abc_deg=abc,
    )
