"""The robot program rmp writes: header, cell settings, feeds and the ordered motion points.

:class:`RobotProgram` is the plain data the KRL writer turns into ``<NAME>.src``/``<NAME>.dat``.
Poses are TCP frames in the robot base frame; the writer expresses them in ``$BASE`` with
``T_base_krlbase``, the workpiece frame in the robot base (``BASE_DATA`` is the workpiece frame
in ``$WORLD``, ``T_world_base · T_base_krlbase``, docs/job-format.md "Frames").
:func:`make_program_name` turns a job name into a KRL module name; :func:`program_from_motion`
fills a program from a job, its settings and the planned motion.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field

import numpy as np

from rmp.filenames import is_windows_device_name
from rmp.io.krlnames import KRL_NAME_MAX, KRL_RESERVED, is_krl_name
from rmp.job.model import Job, SpindleSpeed
from rmp.motion import KINDS, Motion
from rmp.resource import status_turn, xyzabc_from_pose
from rmp.settings import Settings

#: Longest name :func:`make_program_name` returns: leaves room for the ``_P01`` part suffix.
PROGRAM_NAME_MAX = KRL_NAME_MAX - 4


def make_program_name(job_name: str) -> str:
    """A valid, deterministic KRL module name for a job (at most 20 characters).

    Letters, digits and ``_`` are kept, every other run of characters becomes one ``_``; a name
    starting with a digit gets the prefix ``P_``; a KRL keyword or a Windows device name (``CON``,
    ``NUL`` …, which cannot name a file there) gets the suffix ``_PRG``. Names
    longer than 20 characters are cut to 11 characters plus ``_`` and 8 hex digits of the
    SHA-1 of the job name, so distinct long names stay distinct. The 20-character limit leaves
    room for the ``_P01`` suffix of split parts within KRL's 24 characters.

    >>> make_program_name("paper square (v2)")
    'paper_square_v2'
    """
    text = str(job_name)
    name = re.sub(r"[^A-Za-z0-9_]+", "_", text.encode("ascii", "replace").decode("ascii"))
    name = re.sub(r"_+", "_", name).strip("_")
    if not name:
        name = "rmp_program"
    if name[0].isdigit():
        name = "P_" + name
    if name.upper() in KRL_RESERVED or is_windows_device_name(name):
        name += "_PRG"
    if len(name) > PROGRAM_NAME_MAX:
        digest = hashlib.sha1(text.encode("utf-8")).hexdigest()[:8]
        name = name[:11].rstrip("_") + "_" + digest
    return name


def _array(value, shape_tail: tuple, name: str, dtype=float) -> np.ndarray:
    arr = np.array(value, dtype=dtype)
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        raise ValueError(f"{name} must have shape (N, {', '.join(map(str, shape_tail))})")
    return arr


@dataclass(frozen=True)
class LoadData:
    """KUKA ``LOAD_DATA[number]``: the tool's mass (kg), centre of mass ``cm_xyzabc`` (X, Y, Z mm
    and the principal axes' A, B, C deg, in ``$FLANGE``) and principal moments ``j_kg_m2``
    (kg·m²; None: the tool file gives none, written as 0)."""

    number: int
    mass_kg: float
    cm_xyzabc: tuple[float, ...]
    j_kg_m2: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not (1 <= int(self.number) and self.mass_kg >= 0 and len(self.cm_xyzabc) == 6):
            raise ValueError("load data need a number >= 1, a mass >= 0 and CM X..C")
        if self.j_kg_m2 is not None and (len(self.j_kg_m2) != 3 or min(self.j_kg_m2) < 0):
            raise ValueError("load inertia J needs 3 moments >= 0")


@dataclass(frozen=True)
class SpindleCommand:
    """The spindle speed the program sets before cutting: ``$ANOUT[output] = rpm / max_rpm`` or
    the subprogram call ``call(rpm)`` (exactly one of ``output`` and ``call``)."""

    rpm: float
    output: int | None = None
    max_rpm: float | None = None
    call: str | None = None

    def __post_init__(self) -> None:
        if (self.output is None) == (self.call is None):
            raise ValueError("a spindle command is an $ANOUT output or a subprogram call")
        if self.call is not None and not is_krl_name(self.call):
            raise ValueError(f"spindle subprogram {self.call!r} is not a valid KRL name")
        if self.output is not None:
            if self.max_rpm is None or not self.max_rpm > 0:
                raise ValueError("an $ANOUT spindle speed needs the spindle's maximum speed")
            if not -1.0 <= self.anout_value <= 1.0:
                raise ValueError(f"$ANOUT value {self.anout_value:g} outside [-1, 1]")

    @property
    def anout_value(self) -> float:
        """``rpm / max_rpm``, the analog output value."""
        return float(self.rpm) / float(self.max_rpm)


@dataclass
class RobotProgram:
    """Everything the KRL writer needs, filled by ``rmp plan`` from the plan.

    Attributes
    ----------
    name : str
        KRL module name (see :func:`make_program_name`); the files are ``<name>.src/.dat``.
    job, planner, objective : str
        Header fields.
    seed : int or None
        Planner seed (header).
    rmp_version : str
        Header field; the header holds no timestamp so the output is reproducible.
    tool_number, base_number : int
        ``TOOL_DATA[n]`` and ``BASE_DATA[n]`` the program selects.
    T_base_krlbase : ndarray, shape (4, 4)
        The ``$BASE`` frame (the workpiece frame) in the robot base frame; E6POS are in it.
    T_world_base : ndarray, shape (4, 4)
        The robot base (``$ROBROOT``) in ``$WORLD``; ``BASE_DATA = T_world_base · T_base_krlbase``.
    load : LoadData or None
        ``$LOAD`` selected beside ``$TOOL`` and stated in the header (None: not written).
    spindle_speed : SpindleCommand or None
        How the program sets the spindle speed (None: only ``$OUT`` switches the spindle).
    tool_xyzabc : ndarray, shape (6,)
        Flange → TCP as X, Y, Z (mm), A, B, C (deg): the ``TOOL_DATA`` value the controller holds.
    spindle_output : int
        ``$OUT`` number that runs the spindle.
    spindle_dwell_s : float
        Wait after switching the spindle on.
    home_deg : ndarray, shape (6,)
        Home joint values A1..A6 in degrees (``PTP`` E6AXIS at start and end).
    feed_m_s, entering_feed_m_s : float
        ``$VEL.CP`` along the path and for the plunge, m/s.
    ori_speed_deg_s : float
        ``$VEL.ORI1``/``$VEL.ORI2`` for the in-place corner turns, deg/s.
    cdis_mm : float
        ``$APO.CDIS`` blending distance of the path points, mm.
    retract_feed_m_s : float or None
        ``$VEL.CP`` of the retract; None: the entering feed.
    ptp_vel_pct : float
        ``BAS(#VEL_PTP, ...)`` axis speed of the PTP moves, percent.
    planner_note : str or None
        Header line on the planner choice (why ``auto`` did not run T-RRT); None for none.
    compensated : bool
        The targets are pre-deflected (offline deflection compensation, header field).
    T_base_tcp : ndarray, shape (N, 4, 4)
        Commanded TCP frames in the robot base frame.
    q : ndarray, shape (N, 6)
        Joint values in rad as executed (A4/A6 unwrapped).
    status, turn : ndarray of int, shape (N,)
        KUKA Status and Turn of ``q``.
    kind : ndarray of str, shape (N,)
        One of :data:`KINDS` per point, in program order.
    edge : ndarray of int, shape (N,)
        0-based edge of path/corner points, −1 outside edges.
    k, dalpha_deg : ndarray, shape (N,)
        RMP state of each point (NaN where it has none).
    passes : ndarray of int, shape (N,), or None
        1-based depth pass of each point of a program of several passes (each in a
        ``PASS i OF n`` fold); None: one pass, no such folds.
    """

    name: str
    job: str
    planner: str
    objective: str
    seed: int | None
    rmp_version: str
    tool_number: int
    base_number: int
    tool_xyzabc: np.ndarray
    spindle_output: int
    spindle_dwell_s: float
    home_deg: np.ndarray
    feed_m_s: float
    entering_feed_m_s: float
    ori_speed_deg_s: float
    cdis_mm: float
    T_base_tcp: np.ndarray
    q: np.ndarray
    status: np.ndarray
    turn: np.ndarray
    kind: np.ndarray
    edge: np.ndarray
    k: np.ndarray
    dalpha_deg: np.ndarray
    T_base_krlbase: np.ndarray = field(default_factory=lambda: np.eye(4))
    T_world_base: np.ndarray = field(default_factory=lambda: np.eye(4))
    retract_feed_m_s: float | None = None
    ptp_vel_pct: float = 20.0
    planner_note: str | None = None
    load: LoadData | None = None
    spindle_speed: SpindleCommand | None = None
    compensated: bool = False
    passes: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not is_krl_name(self.name):
            raise ValueError(f"program name {self.name!r} is not a valid KRL name")
        self.T_base_tcp = _array(self.T_base_tcp, (4, 4), "T_base_tcp")
        n = self.T_base_tcp.shape[0]
        if n == 0:
            raise ValueError("a program needs at least one motion point")
        self.q = _array(self.q, (6,), "q")
        self.status = _array(self.status, (), "status", np.int64)
        self.turn = _array(self.turn, (), "turn", np.int64)
        self.kind = _array(self.kind, (), "kind", str)
        self.edge = _array(self.edge, (), "edge", np.int64)
        self.k = _array(self.k, (), "k")
        self.dalpha_deg = _array(self.dalpha_deg, (), "dalpha_deg")
        for attr in ("q", "status", "turn", "kind", "edge", "k", "dalpha_deg"):
            if getattr(self, attr).shape[0] != n:
                raise ValueError(f"{attr} has {getattr(self, attr).shape[0]} rows, expected {n}")
        if self.passes is not None:
            self.passes = _array(self.passes, (), "passes", np.int64)
            if self.passes.shape[0] != n or self.passes.min() < 1:
                raise ValueError(f"passes must have {n} rows of 1-based pass numbers")
        bad = sorted(set(self.kind.tolist()) - set(KINDS))
        if bad:
            raise ValueError(f"unknown motion kinds {bad}; expected {KINDS}")
        for attr in ("T_base_krlbase", "T_world_base"):
            value = np.array(getattr(self, attr), float)
            if value.shape != (4, 4):
                raise ValueError(f"{attr} must have shape (4, 4)")
            setattr(self, attr, value)
        self.tool_xyzabc = np.array(self.tool_xyzabc, float).reshape(6)
        self.home_deg = np.array(self.home_deg, float).reshape(6)
        for attr in ("feed_m_s", "entering_feed_m_s", "ori_speed_deg_s"):
            if not float(getattr(self, attr)) > 0:
                raise ValueError(f"{attr} must be positive")
        if self.retract_feed_m_s is not None and not self.retract_feed_m_s > 0:
            raise ValueError("retract_feed_m_s must be positive")
        if not (self.cdis_mm >= 0 and self.spindle_dwell_s >= 0 and 0 < self.ptp_vel_pct <= 100):
            raise ValueError("cdis_mm and spindle_dwell_s must be >= 0, ptp_vel_pct in (0, 100]")

    @property
    def n_points(self) -> int:
        return int(self.T_base_tcp.shape[0])


def program_from_motion(
    job: Job,
    motion: Motion,
    settings: Settings,
    seed: int | None,
    rmp_version: str,
    compensated: bool = False,
) -> RobotProgram:
    """Fill a :class:`RobotProgram` from the job's cell and process and the planned motion
    (``compensated``: its targets are the pre-deflected commanded poses)."""
    cell, process = job.cell, job.process
    robot, ee = cell.robot, cell.end_effector
    status, turn = status_turn(robot, motion.q)
    j = None if ee.inertia_kg_m2 is None else tuple(float(v) for v in ee.inertia_kg_m2)
    load = LoadData(
        int(cell.load_number), float(ee.mass_kg), (*map(float, ee.com_mm),
        *map(float, ee.inertia_abc_deg)), j,
    )  # fmt: skip
    return RobotProgram(
        name=make_program_name(job.name),
        job=job.name,
        planner=settings.planner.value,
        objective=settings.objective.value,
        seed=seed,
        rmp_version=rmp_version,
        tool_number=int(cell.tool_number),
        base_number=int(cell.base_number),
        tool_xyzabc=xyzabc_from_pose(np.asarray(ee.T_flange_tcp, float)),
        spindle_output=int(cell.spindle_output),
        spindle_dwell_s=float(cell.spindle_dwell_s),
        home_deg=np.degrees(np.asarray(cell.home_rad, float)),
        feed_m_s=float(process.feed_mm_min) / 60000.0,
        entering_feed_m_s=float(process.entering_feed_mm_min) / 60000.0,
        ori_speed_deg_s=settings.corner_speed_deg_s,
        cdis_mm=settings.blend_mm,
        T_base_tcp=motion.T_base_tcp,
        q=motion.q,
        status=status,
        turn=turn,
        kind=motion.kind,
        edge=motion.edge,
        k=motion.k,
        dalpha_deg=motion.dalpha_deg,
        T_base_krlbase=np.asarray(job.T_base_part, float),
        T_world_base=np.asarray(cell.T_world_base, float),
        planner_note=settings.planner_choice.header_note(),
        load=load,
        spindle_speed=spindle_command(cell.spindle_speed, float(process.spindle_speed_rpm)),
        compensated=bool(compensated),
    )


def spindle_command(spindle: SpindleSpeed | None, rpm: float) -> SpindleCommand | None:
    """The program's spindle command for the cell's speed interface (None: the cell has none)."""
    if spindle is None:
        return None
    if spindle.kind == "call":
        return SpindleCommand(rpm, call=spindle.subprogram)
    return SpindleCommand(rpm, output=spindle.output, max_rpm=spindle.max_rpm)
