"""costmap.csv and path.csv against Python's own formatting, value by value: the array
formatter (slots of digit groups, NUL bytes dropped) gives every byte that
``"%.{d}f" % (round(x, d) + 0.0)`` gives, on one thread and on several."""

from __future__ import annotations

import types

import numpy as np
import pytest

from rmp.output import costmap_csv_text, path_csv_text, write_costmap_csv
from rmp.output.fixed import Fixed, csv_lines
from rmp.output.tables import CSV_BLOCK_ROWS
from rmp.resource import abc_from_matrix


def _ref(x, d: int) -> list[str]:
    return [f"{v:.{d}f}" for v in (np.round(np.asarray(x, float), d) + 0.0).ravel().tolist()]


def _map(n_k: int, n_a: int, seed: int = 0):
    """A cost map with every kind of value: NaN states, negative and tiny deviations, costs
    above 10 mm, rows beyond k = 1000 (more integer digits) and halfway cases."""
    rng = np.random.default_rng(seed)
    k = np.round(np.linspace(0.0, 1234.5678, n_k), 4)
    a = np.linspace(-180.0, 180.0, n_a)
    cost = rng.uniform(0.0, 1.5, (n_k, n_a))
    cost[rng.random((n_k, n_a)) < 0.05] = 12.345
    valid = rng.random((n_k, n_a)) > 0.2
    dx = rng.normal(0.0, 0.4, (n_k, n_a, 3))
    dx[rng.random((n_k, n_a)) < 0.1] *= 1e-7  # rounds to -0: written as 0
    dx[rng.random((n_k, n_a)) < 0.05] = np.round(dx[0, 0], 6) + 5e-7  # halfway
    gone = rng.random((n_k, n_a)) < 0.1
    cost[gone], dx[gone] = np.nan, np.nan
    return types.SimpleNamespace(k=k, dalpha_deg=a, cost_mm=cost, valid=valid, dx_mm=dx)


def _costmap_reference(cm) -> str:
    n_k, n_a = cm.cost_mm.shape
    cols = [
        _ref(np.repeat(cm.k, n_a), 4),
        _ref(np.tile(cm.dalpha_deg, n_k), 5),
        _ref(cm.cost_mm, 6),
        ["1" if v else "0" for v in cm.valid.ravel().tolist()],
        *(_ref(cm.dx_mm[:, :, i], 6) for i in range(3)),
    ]
    header = "k,dalpha_deg,cost_mm,valid,dx_mm,dy_mm,dz_mm\n"
    return header + "".join(",".join(r) + "\n" for r in zip(*cols, strict=True))


def test_costmap_csv_is_python_formatting_byte_for_byte():
    cm = _map(2 * CSV_BLOCK_ROWS + 17, 37)
    assert costmap_csv_text(cm) == _costmap_reference(cm)


def test_costmap_csv_in_worker_processes_is_the_same_bytes(tmp_path, monkeypatch):
    """A map above the parallel threshold is formatted in blocks by two worker processes:
    the same bytes."""
    from rmp.rmpspace import parallel

    cm = _map(3 * CSV_BLOCK_ROWS + 5, 361, seed=1)
    monkeypatch.setattr(parallel, "PARALLEL_MIN_STATES", 1000)
    monkeypatch.setenv("RMP_THREADS", "2")
    two = write_costmap_csv(tmp_path / "two.csv", cm).read_bytes()
    monkeypatch.setenv("RMP_THREADS", "1")
    one = write_costmap_csv(tmp_path / "one.csv", cm).read_bytes()
    assert two == one == _costmap_reference(cm).encode()


def test_path_csv_is_python_formatting_byte_for_byte():
    rng = np.random.default_rng(5)
    n = 300
    R, _ = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = R * np.sign(np.linalg.det(R))[:, None, None]
    T[:, :3, 3] = rng.uniform(-3000.0, 3000.0, (n, 3))
    cols = dict(
        k=np.linspace(0.0, 400.0, n), dalpha_deg=rng.uniform(-180, 180, n), T_base_tcp=T,
        q=rng.uniform(-3, 3, (n, 6)), status=rng.integers(0, 8, n), turn=rng.integers(-40, 64, n),
        tau_Nmm=rng.normal(0, 1e6, (n, 6)), dq_rad=rng.normal(0, 1e-4, (n, 6)),
        dx_mm=rng.normal(0, 0.2, (n, 3)),
    )  # fmt: skip
    tau, dq, dx = cols["tau_Nmm"] / 1000.0, np.degrees(cols["dq_rad"]), cols["dx_mm"]
    abc = np.asarray(abc_from_matrix(T[:, :3, :3]))
    dev = np.linalg.norm(dx, axis=1)
    ref = [_ref(cols["k"], 4), _ref(cols["dalpha_deg"], 5)]
    ref += [_ref(T[:, i, 3], 4) for i in range(3)] + [_ref(abc[:, i], 5) for i in range(3)]
    ref += [_ref(np.degrees(cols["q"][:, i]), 5) for i in range(6)]
    ref += [[str(v) for v in cols["status"].tolist()], [str(v) for v in cols["turn"].tolist()]]
    ref += [_ref(tau[:, i], 4) for i in range(6)] + [_ref(dq[:, i], 7) for i in range(6)]
    ref += [_ref(dev, 6)] + [_ref(dx[:, i], 6) for i in range(3)] + [["nan"] * n] * 3
    ref += [_ref(T[:, i, 3], 4) for i in range(3)] + [_ref(abc[:, i], 5) for i in range(3)]
    ref += [_ref(dev, 6)]
    text = path_csv_text(**cols)
    assert text.split("\n", 1)[1] == "".join(",".join(r) + "\n" for r in zip(*ref, strict=True))
    empty = {key: np.asarray(v)[:0] for key, v in cols.items()}
    assert path_csv_text(**empty) == text.split("\n", 1)[0] + "\n"


@pytest.mark.parametrize("decimals", [0, 2, 3, 8])
def test_every_slot_layout_joins_into_lines(decimals):
    """Integer parts of 1 to 12 digits (up to four groups), with decimals and without, whose
    last slot has no free byte (0 and 3 decimals): the separators still land between fields."""
    rng = np.random.default_rng(decimals)
    x = rng.choice([-1.0, 1.0], 500) * 10.0 ** rng.uniform(-3, 12 - decimals, 500)
    x[::50] = np.nan
    x[1] = 0.99 * 10.0 ** (12 - decimals)
    fields = [Fixed.of(x, decimals), Fixed.of(-x[::-1], decimals)]
    assert fields[0].groups == -(-len(str(int(x[1]))) // 3) and fields[0].text is None
    lines = csv_lines(fields)
    expected = "".join(
        f"{a},{b}\n" for a, b in zip(_ref(x, decimals), _ref(-x[::-1], decimals), strict=True)
    )
    assert lines.decode() == expected
