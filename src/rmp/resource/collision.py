"""Collisions of the robot's and the tool's solids with fixed obstacles (FCL narrow phase).

A :class:`CollisionScene` holds the moving bodies (robot link envelopes and tool solids, each
grown by the clearance) and the obstacles (boxes and meshes in the robot base frame). A body
collides when its grown solid meets an obstacle: it comes closer than the clearance (the grown
box and cylinder corners make the test a little stricter, up to √3 × clearance at a corner).

:func:`body_frames` places every body at joint values q (N, 6) from the chain
(:func:`rmp.resource.chain.link_frames`); :func:`first_hits` tests states: a vectorised
broad phase (world AABBs of every body against every obstacle) and the exact FCL test only for
the (state, body, obstacle) triples whose bounds overlap.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rmp.resource.chain import link_frames
from rmp.resource.robot import Robot
from rmp.resource.solids import Solid, world_aabbs
from rmp.tolerances import CLEARANCE_BOUND_SLACK_MM, COAXIAL_COS_TOL, COAXIAL_OFFSET_TOL_MM


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A fixed obstacle: ``solid`` in the robot base frame, ``label`` as messages name it
    (``table 'Table'``, ``fixture 'clamp_2'``, ``workpiece``) and its ``kind`` (``table``,
    ``fixture``, ``workpiece``)."""

    solid: Solid
    label: str
    kind: str


def _fcl_geometry(solid: Solid):
    import fcl

    d = np.asarray(solid.dims_mm, float)
    if solid.shape == "box":
        return fcl.Box(*d)
    if solid.shape == "cylinder":
        return fcl.Cylinder(d[0], d[1])
    if solid.shape == "capsule":
        return fcl.Capsule(d[0], d[1])
    bvh = fcl.BVHModel()
    bvh.beginModel(len(solid.vertices), len(solid.faces))
    bvh.addSubModel(np.asarray(solid.vertices, float), np.asarray(solid.faces, np.int32))
    bvh.endModel()
    return bvh


def _fcl_object(solid: Solid, T: np.ndarray):
    import fcl

    return fcl.CollisionObject(_fcl_geometry(solid), fcl.Transform(T[:3, :3], T[:3, 3]))


def _obstacle_bounds(solid: Solid) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corner (3,) of an obstacle's AABB in the base frame."""
    T = solid.T_parent_solid
    if solid.shape == "mesh":
        v = np.asarray(solid.vertices, float) @ T[:3, :3].T + T[:3, 3]
        return v.min(axis=0), v.max(axis=0)
    c, h = world_aabbs(solid.half_extents(), T)
    return c - h, c + h


@dataclass(eq=False)
class CollisionScene:
    """Moving bodies (grown by ``clearance_mm``) and fixed obstacles of one cell and job.

    ``bodies`` are robot envelopes (link 0..6) and tool solids (link 7, $FLANGE); ``cutter``
    names the body that may touch the workpiece (the cutter cuts it; other checks judge that
    contact). ``allowed (B, M)`` is True for the pairs that are tested. ``coaxial (B,)`` marks
    the tool's solids of revolution about the tool axis (``T_flange_tcp`` z): turning the tool
    about its axis does not move them.
    """

    robot: Robot
    bodies: tuple[Solid, ...]
    obstacles: tuple[Obstacle, ...]
    clearance_mm: float
    cutter: str | None = None
    T_flange_tcp: np.ndarray | None = None
    grown: tuple[Solid, ...] = field(init=False, repr=False)
    allowed: np.ndarray = field(init=False, repr=False)
    half: np.ndarray = field(init=False, repr=False)
    lo: np.ndarray = field(init=False, repr=False)
    hi: np.ndarray = field(init=False, repr=False)
    coaxial: np.ndarray = field(init=False, repr=False)
    _objects: tuple | None = field(default=None, init=False, repr=False)

    def __post_init__(self):
        self.grown = tuple(b.grown(self.clearance_mm) for b in self.bodies)
        self.half = np.array([b.half_extents() for b in self.grown]).reshape(-1, 3)
        bounds = [_obstacle_bounds(o.solid) for o in self.obstacles]
        self.lo = np.array([b[0] for b in bounds]).reshape(-1, 3)
        self.hi = np.array([b[1] for b in bounds]).reshape(-1, 3)
        allowed = np.ones((len(self.bodies), len(self.obstacles)), bool)
        for i, b in enumerate(self.bodies):
            for j, o in enumerate(self.obstacles):
                allowed[i, j] = not (b.name == self.cutter and o.kind == "workpiece")
        self.allowed = allowed
        self.coaxial = np.array([self._is_coaxial(b) for b in self.bodies], bool)

    def _is_coaxial(self, b: Solid) -> bool:
        if b.link != 7 or b.shape not in ("cylinder", "capsule") or self.T_flange_tcp is None:
            return False
        axis, origin = self.T_flange_tcp[:3, 2], self.T_flange_tcp[:3, 3]
        offset = b.T_parent_solid[:3, 3] - origin
        off_axis = np.linalg.norm(offset - (offset @ axis) * axis)
        parallel = abs(b.T_parent_solid[:3, 2] @ axis) > 1.0 - COAXIAL_COS_TOL
        return bool(parallel and off_axis < COAXIAL_OFFSET_TOL_MM)

    @property
    def links(self) -> np.ndarray:
        """The link (0..7) each body hangs on, (B,)."""
        return np.array([b.link for b in self.bodies], int)

    @property
    def empty(self) -> bool:
        return not bool(self.allowed.any())

    def pair_label(self, pair: int) -> str:
        """``'<body> vs <obstacle>'`` of pair index ``body · M + obstacle``."""
        b, o = divmod(int(pair), len(self.obstacles))
        return f"{self.bodies[b].name} vs {self.obstacles[o].label}"

    def objects(self):
        """FCL objects of the grown bodies and the obstacles (built on first use)."""
        if self._objects is None:
            eye = np.eye(4)
            bodies = tuple(_fcl_object(b, eye) for b in self.grown)
            obst = tuple(_fcl_object(o.solid, o.solid.T_parent_solid) for o in self.obstacles)
            self._objects = (bodies, obst)
        return self._objects


def joint_reach(scene: CollisionScene, sel=None) -> np.ndarray:
    """ρ (6,): no point of the bodies ``sel`` (default all) or of their bounding boxes is
    farther than ρ_i from joint i (mm), in any configuration.

    Turning the joints by Δq moves every such point by at most Σ ρ_i |Δq_i|."""
    robot = scene.robot
    o = np.linalg.norm(np.asarray(robot.joint_origins_mm, float), axis=1)  # joint i in link i-1
    rho = np.zeros(6)
    sel = range(len(scene.grown)) if sel is None else sel
    for b in (scene.grown[i] for i in sel):
        tip = np.linalg.norm(b.T_parent_solid[:3, 3]) + np.linalg.norm(b.half_extents())
        for i in range(min(b.link, 6)):  # joint i (0-based) moves links i+1 .. 6 and the tool
            rho[i] = max(rho[i], o[i + 1 : min(b.link, 6)].sum() + tip)
    return rho


def parent_frames(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Frames (N, 8, 4, 4) a body can hang on at joint values ``q (N, 6)``: the base (0), links
    1..6 and $FLANGE (7)."""
    q = np.asarray(q, float).reshape(-1, 6)
    F = link_frames(robot, q)
    return np.concatenate([np.broadcast_to(np.eye(4), (len(q), 1, 4, 4)), F], axis=1)


def _extents(solid: Solid) -> tuple[np.ndarray, float, float]:
    """Box half extents (3,), or for a cylinder/capsule (0, radius, half length) with a kind
    code: (h, r, l) where the world AABB half is |R|·h + |z|·l + r·(1 or √(1 - z²))."""
    d = np.asarray(solid.dims_mm, float)
    if solid.shape in ("cylinder", "capsule"):
        return np.zeros(3), d[0], d[1] / 2.0
    return solid.half_extents(), 0.0, 0.0


def body_aabbs(scene: CollisionScene, parents: np.ndarray, sel) -> tuple[np.ndarray, np.ndarray]:
    """Exact world AABBs of the grown bodies ``sel (B',)`` hanging on ``parents (N, B', 4, 4)``
    (the frame of each body's link): lower and upper corners (N, B', 3).

    A box's half extents are |R| · h; a capsule's |z| · l + r; a cylinder's
    |z| · l + r √(1 − z²) (z the world axis, l the half length, r the radius)."""
    sel = np.asarray(sel, int)
    local = np.array([scene.grown[b].T_parent_solid for b in sel]).reshape(-1, 4, 4)
    ext = [_extents(scene.grown[b]) for b in sel]
    h = np.array([e[0] for e in ext]).reshape(-1, 3)
    r = np.array([e[1] for e in ext])
    half_len = np.array([e[2] for e in ext])
    cyl = np.array([scene.grown[b].shape == "cylinder" for b in sel])
    R = parents[..., :3, :3] @ local[:, :3, :3]  # (N, B', 3, 3)
    c = (parents[..., :3, :3] @ local[:, :3, 3:4])[..., 0] + parents[..., :3, 3]
    z = np.abs(R[..., 2])  # the solid's z axis in the world, (N, B', 3)
    rim = np.where(cyl[:, None], np.sqrt(np.clip(1.0 - z * z, 0.0, None)), 1.0)
    half = (np.abs(R) @ h[:, :, None])[..., 0] + z * half_len[:, None] + rim * r[:, None]
    return c - half, c + half


def aabb_gaps(scene: CollisionScene, lo: np.ndarray, hi: np.ndarray, sel) -> np.ndarray:
    """Least distance (N, B') between the AABBs ``lo, hi (N, B', 3)`` of bodies ``sel`` and
    the obstacles' AABBs they are tested against (0 where they overlap), mm."""
    allowed = scene.allowed[np.asarray(sel, int)]  # (B', M)
    best = np.full(lo.shape[:2], np.inf)
    for m in range(len(scene.obstacles)):  # component by component: (N, B') arrays
        sq = None
        for c in range(3):
            d = np.maximum(scene.lo[m, c] - hi[..., c], lo[..., c] - scene.hi[m, c])
            np.maximum(d, 0.0, out=d)
            d *= d
            if sq is None:
                sq = d
            else:
                sq += d  # (x² + y²) + z², the order of np.sum over the last axis
        np.sqrt(sq, out=sq)
        np.minimum(best, np.where(allowed[:, m], sq, np.inf), out=best)
    return best


def broad_phase(scene: CollisionScene, parents: np.ndarray, sel=None) -> np.ndarray:
    """(N, B, M) bool: the exact world AABB of body b at state n overlaps obstacle m's (and the
    pair is tested); only the bodies ``sel`` (default all) can be candidates.
    ``parents (N, 8, 4, 4)`` from :func:`parent_frames`."""
    sel = np.arange(len(scene.bodies)) if sel is None else np.asarray(sel, int)
    out = np.zeros((len(parents), len(scene.bodies), len(scene.obstacles)), bool)
    lo, hi = body_aabbs(scene, parents[:, scene.links[sel]], sel)
    overlap = (lo[:, :, None] <= scene.hi[None, None]) & (hi[:, :, None] >= scene.lo[None, None])
    out[:, sel] = np.all(overlap, axis=-1) & scene.allowed[sel][None]
    return out


def narrow_phase(scene: CollisionScene, parents: np.ndarray, cand: np.ndarray) -> np.ndarray:
    """First colliding pair (``body · M + obstacle``) of every state, -1 when none: (N,) int.

    Only the candidate triples ``cand (N, B, M)`` (from :func:`broad_phase`) are tested;
    ``parents (N, 8, 4, 4)`` from :func:`parent_frames`."""
    import fcl

    out = np.full(len(parents), -1, np.int64)
    if not cand.any():
        return out
    bodies, obst = scene.objects()
    request = fcl.CollisionRequest()
    n_obst = len(scene.obstacles)
    links = scene.links
    for n, b, m in zip(*np.nonzero(cand), strict=True):
        if out[n] >= 0:
            continue
        T = parents[n, links[b]] @ scene.bodies[b].T_parent_solid
        bodies[b].setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
        if fcl.collide(bodies[b], obst[m], request, fcl.CollisionResult()):
            out[n] = b * n_obst + m
    return out


def first_hits(scene: CollisionScene, q: np.ndarray, T_base_flange=None) -> np.ndarray:
    """First colliding pair of every state ``q (N, 6)`` (-1: clear), (N,) int.

    ``T_base_flange (N, 4, 4)``, when given, places the tool solids (else FK of q)."""
    if scene.empty or len(q) == 0:
        return np.full(len(q), -1, np.int64)
    parents = parent_frames(scene.robot, q)
    if T_base_flange is not None:
        parents[:, 7] = T_base_flange
    return narrow_phase(scene, parents, broad_phase(scene, parents))


def bounding_radius(solid: Solid) -> float:
    """Radius (mm) of a sphere about the solid's frame origin that holds the solid."""
    return float(np.linalg.norm(solid.half_extents()))


def clearance_bounds(scene: CollisionScene, parents: np.ndarray) -> np.ndarray:
    """Lower bounds (N, B, M) of the distance of body b to obstacle m at the parent frames
    ``parents (N, 8, 4, 4)``: the gap between their bounding spheres (:func:`bounding_radius`;
    +inf for the pairs not tested, ``scene.allowed``)."""
    T = parents[:, scene.links] @ np.stack([b.T_parent_solid for b in scene.bodies])
    r_b = np.array([bounding_radius(b) for b in scene.bodies])
    c_o = np.array([o.solid.T_parent_solid[:3, 3] for o in scene.obstacles]).reshape(-1, 3)
    r_o = np.array([bounding_radius(o.solid) for o in scene.obstacles])
    gap = np.linalg.norm(T[:, :, None, :3, 3] - c_o[None, None], axis=-1)
    gap -= r_b[None, :, None] + r_o[None, None, :]
    return np.where(scene.allowed[None], gap, np.inf)


def clearances(scene: CollisionScene, q: np.ndarray) -> np.ndarray:
    """The least distance (N,) of the (not grown) bodies to the obstacles over the tested pairs
    at joint values ``q (N, 6)``, mm (FCL distance; 0 where they touch or overlap).

    The pairs of a state are measured nearest bound first (:func:`clearance_bounds`); a pair
    whose bound exceeds the state's least distance so far by ``CLEARANCE_BOUND_SLACK_MM``
    cannot be the least, and is not measured (the same numbers as measuring every pair)."""
    import fcl

    out = np.full(len(q), np.inf)
    if scene.empty:
        return out
    parents = parent_frames(scene.robot, q)
    bound = clearance_bounds(scene, parents)
    obst = [_fcl_object(o.solid, o.solid.T_parent_solid) for o in scene.obstacles]
    objs = [_fcl_object(body, np.eye(4)) for body in scene.bodies]
    n_obst = len(scene.obstacles)
    for n in range(len(q)):
        flat = bound[n].ravel()
        for pair in np.argsort(flat, kind="stable"):
            if not flat[pair] <= out[n] + CLEARANCE_BOUND_SLACK_MM:  # +inf: not a tested pair
                break
            b, m = divmod(int(pair), n_obst)
            T = parents[n, scene.links[b]] @ scene.bodies[b].T_parent_solid
            objs[b].setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
            d = fcl.distance(objs[b], obst[m], fcl.DistanceRequest(), fcl.DistanceResult())
            out[n] = min(out[n], max(float(d), 0.0))
    return out
