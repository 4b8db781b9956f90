"""CSV outputs: ``costmap.csv`` (every grid state of the cost map) and ``path.csv`` (the program).

Fixed decimals per column, ``-0`` written as ``0``, ``\\n`` line ends, a header line; the same
input gives the same bytes. Lengths mm, angles deg, torques N·m (the model works in N·mm).
"""

from __future__ import annotations

from contextlib import closing
from pathlib import Path

import numpy as np

from rmp.output.fixed import SLOT, Fixed, compact, csv_lines, slots
from rmp.resource import abc_from_matrix
from rmp.rmpspace.parallel import map_blocks

COSTMAP_COLUMNS = ("k", "dalpha_deg", "cost_mm", "valid", "dx_mm", "dy_mm", "dz_mm")

PATH_COLUMNS = (
    ("k", "dalpha_deg", "x_mm", "y_mm", "z_mm", "a_deg", "b_deg", "c_deg")
    + tuple(f"a{i}_deg" for i in range(1, 7))
    + ("s", "t")
    + tuple(f"tau{i}_Nm" for i in range(1, 7))
    + tuple(f"dq{i}_deg" for i in range(1, 7))
    + ("dev_mm", "dev_x_mm", "dev_y_mm", "dev_z_mm")
    + ("dev_gravity_mm", "dev_process_mm", "dev_both_mm")
    + ("x_cmd_mm", "y_cmd_mm", "z_cmd_mm", "a_cmd_deg", "b_cmd_deg", "c_cmd_deg", "residual_mm")
)

#: Decimals per quantity.
DEC_K = 4
DEC_DEG = 5
DEC_MM = 4
DEC_DEV_MM = 6
DEC_NM = 4
DEC_DQ_DEG = 7


#: Map rows formatted at a time when writing costmap.csv: the slots of a block of 361 columns
#: (about 1 MB) stay in the CPU caches while its fields are written and compacted; 256 rows were
#: a third slower per row. The text does not depend on it.
CSV_BLOCK_ROWS = 32

#: The ``valid`` field of costmap.csv with its comma, as a slot (``0,`` or ``1,``).
_VALID_SLOTS = np.array([ord("0") | ord(",") << 8, ord("1") | ord(",") << 8], SLOT)


def _costmap_block(k, a_slots, cost, valid, dx, r0: int, r1: int) -> bytes:
    """Rows ``r0 .. r1-1`` of the map as costmap.csv lines (each ending in a newline); the
    ``dalpha_deg`` field of every column is ``a_slots (n_a, s)``, comma included."""
    n_r, n_a = r1 - r0, a_slots.shape[0]
    k_slots = slots(Fixed.of(k[r0:r1], DEC_K), ",")
    cost_f = Fixed.of(cost[r0:r1], DEC_DEV_MM)
    dx_f = [Fixed.of(dx[r0:r1, :, i], DEC_DEV_MM) for i in range(3)]
    head = k_slots.shape[1] + a_slots.shape[1]
    widths = [cost_f.n_slots, 1] + [f.n_slots for f in dx_f]
    out = np.empty((n_r, n_a, head + sum(widths)), SLOT)
    out[:, :, : k_slots.shape[1]] = k_slots[:, None, :]
    out[:, :, k_slots.shape[1] : head] = a_slots[None]
    rows = out.reshape(n_r * n_a, -1)
    col = head
    cost_f.write(rows[:, col : col + widths[0]], ord(","))
    col += widths[0]
    rows[:, col] = _VALID_SLOTS.take(valid[r0:r1].ravel().astype(np.intp))
    col += 1
    for i, (f, w) in enumerate(zip(dx_f, widths[2:], strict=True)):
        f.write(rows[:, col : col + w], ord("\n") if i == 2 else ord(","))
        col += w
    return compact(rows)


def _costmap_blocks(costmap, workers: int | None = None):
    """The header, then blocks of costmap.csv text (ASCII bytes), k-major (row i, then column j);
    ``workers``: the processes formatting them (default: ``map_blocks``' choice for the map)."""
    k = np.asarray(costmap.k, float)
    a = np.asarray(costmap.dalpha_deg, float)
    n_k, n_a = k.shape[0], a.shape[0]
    cost = np.asarray(costmap.cost_mm, float).reshape(n_k, n_a)
    valid = np.asarray(costmap.valid, bool).reshape(n_k, n_a)
    dx = np.asarray(costmap.dx_mm, float).reshape(n_k, n_a, 3)
    yield (",".join(COSTMAP_COLUMNS) + "\n").encode("ascii")
    a_slots = slots(Fixed.of(a, DEC_DEG), ",")

    def block(r0: int) -> bytes:
        return _costmap_block(k, a_slots, cost, valid, dx, r0, min(n_k, r0 + CSV_BLOCK_ROWS))

    # a large map's blocks in worker processes (rmp.rmpspace.parallel.map_blocks), in order
    starts = range(0, n_k, CSV_BLOCK_ROWS)
    with closing(map_blocks(block, starts, n_k * n_a, workers)) as blocks:
        yield from blocks


def costmap_csv_text(costmap) -> str:
    """Text of ``costmap.csv``: one row per grid state, k-major (row i, then column j).

    Parameters
    ----------
    costmap : CostMap
        ``k (n_k,)``, ``dalpha_deg (n_a,)``, ``cost_mm (n_k, n_a)``, ``valid (n_k, n_a)``,
        ``dx_mm (n_k, n_a, 3)``.

    Returns
    -------
    str
        Header plus ``n_k · n_a`` rows.
    """
    return b"".join(_costmap_blocks(costmap)).decode("ascii")


def write_costmap_csv(path, costmap) -> Path:
    """Write :func:`costmap_csv_text` to ``path`` block by block (bounded memory)."""
    path = Path(path)
    with path.open("wb") as fh:
        costmap_csv_to(fh, costmap)
    return path


def costmap_csv_to(fh, costmap, workers: int | None = None) -> None:
    """Write :func:`costmap_csv_text` into the binary file ``fh`` block by block, formatted by
    ``workers`` processes (default: as for the map's size)."""
    for block in _costmap_blocks(costmap, workers):
        fh.write(block)


def path_csv_text(
    *,
    k,
    dalpha_deg,
    T_base_tcp,
    q,
    status,
    turn,
    tau_Nmm,
    dq_rad,
    dx_mm,
    dx_by_cause_mm=None,
    T_cmd=None,
    residual_mm=None,
) -> str:
    """Text of ``path.csv``: one row per program point along the path.

    Parameters
    ----------
    k, dalpha_deg : array-like, shape (N,)
        RMP state of each point.
    T_base_tcp : array-like, shape (N, 4, 4)
        Nominal TCP frames in the robot base frame; written as X, Y, Z and KUKA A, B, C.
    q : array-like, shape (N, 6)
        Joint values, rad.
    status, turn : array-like of int, shape (N,)
    tau_Nmm : array-like, shape (N, 6)
        Joint torques in N·mm (Eq. 5); written in N·m.
    dq_rad : array-like, shape (N, 6)
        Joint deflections, rad (Eq. 8); written in degrees.
    dx_mm : array-like, shape (N, 3)
        TCP deviation vector the controller leaves (Eq. 9); ``dev_mm`` is its norm (Eq. 10).
    dx_by_cause_mm : tuple of 3 array-likes, shape (N, 3), optional
        Deviation under the weights alone, the process force alone and both (default: NaN).
    T_cmd : array-like, shape (N, 4, 4), optional
        Programmed (pre-deflected) frames; default the nominal ones.
    residual_mm : array-like, shape (N,), optional
        Predicted distance of the loaded TCP from the nominal point; default ``dev_mm``.
    """

    T = np.asarray(T_base_tcp, float).reshape(-1, 4, 4)
    n = T.shape[0]
    k = np.asarray(k, float).reshape(n)
    al = np.asarray(dalpha_deg, float).reshape(n)
    q = np.asarray(q, float).reshape(n, 6)
    s = np.asarray(status, np.int64).reshape(n)
    t = np.asarray(turn, np.int64).reshape(n)
    tau = np.asarray(tau_Nmm, float).reshape(n, 6) / 1000.0
    dq = np.degrees(np.asarray(dq_rad, float).reshape(n, 6))
    dx = np.asarray(dx_mm, float).reshape(n, 3)
    abc = np.asarray(abc_from_matrix(T[:, :3, :3]), float).reshape(n, 3)
    Tc = T if T_cmd is None else np.asarray(T_cmd, float).reshape(n, 4, 4)
    abc_c = np.asarray(abc_from_matrix(Tc[:, :3, :3]), float).reshape(n, 3)
    causes = dx_by_cause_mm if dx_by_cause_mm is not None else [np.full((n, 3), np.nan)] * 3
    dev = np.linalg.norm(dx, axis=1)
    res = dev if residual_mm is None else np.asarray(residual_mm, float).reshape(n)
    cols = [Fixed.of(k, DEC_K), Fixed.of(al, DEC_DEG)]
    cols += [Fixed.of(T[:, i, 3], DEC_MM) for i in range(3)]
    cols += [Fixed.of(abc[:, i], DEC_DEG) for i in range(3)]
    cols += [Fixed.of(np.degrees(q[:, i]), DEC_DEG) for i in range(6)]
    cols += [Fixed.of(s, 0), Fixed.of(t, 0)]  # integers: "%.0f" is their decimal text
    cols += [Fixed.of(tau[:, i], DEC_NM) for i in range(6)]
    cols += [Fixed.of(dq[:, i], DEC_DQ_DEG) for i in range(6)]
    cols += [Fixed.of(dev, DEC_DEV_MM)]
    cols += [Fixed.of(dx[:, i], DEC_DEV_MM) for i in range(3)]
    cols += [Fixed.of(np.linalg.norm(np.reshape(c, (n, 3)), axis=1), DEC_DEV_MM) for c in causes]
    cols += [Fixed.of(Tc[:, i, 3], DEC_MM) for i in range(3)]
    cols += [Fixed.of(abc_c[:, i], DEC_DEG) for i in range(3)]
    cols += [Fixed.of(res, DEC_DEV_MM)]
    rows = csv_lines(cols).decode("ascii") if n else ""
    return ",".join(PATH_COLUMNS) + "\n" + rows


def write_path_csv(path, **arrays) -> Path:
    """Write :func:`path_csv_text` (same keyword arguments) to ``path``; returns the path."""
    path = Path(path)
    path.write_bytes(path_csv_text(**arrays).encode("ascii"))
    return path
