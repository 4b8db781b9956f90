"""Structure-of-arrays vectors: a 3-vector is three component arrays over a chunk of states.

A component is either an array of shape (n,) (a state quantity) or a Python ``float`` (a robot
or tool constant). A constant that is exactly 0 is a *structural zero*: products and sums skip
it instead of running an array operation. The joint chains of industrial robots are full of such
zeros (axis-aligned links, permutation matrices between frames); measured on the state-cost chain
of ``benchmarks/bench_resource.py``, skipping them in :func:`weighted_sum` (constant matrices)
saves 13-19 % of the time of IK and of the whole chain, in :func:`mul`, :func:`add` and
:func:`sub` (cross products, turns of constant vectors) another 5-9 % of the torques; elsewhere
(products by the constants ±1, scaling by a constant) it saved nothing measurable and is not done.
Only a Python ``float`` is a constant: an ``np.float64`` (a subclass of ``float``) comes from an
array and is never taken for a structural zero.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: The structural zero component.
ZERO = 0.0


class Vec3(NamedTuple):
    """A 3-vector of components (arrays of shape (n,) or constant floats)."""

    x: object
    y: object
    z: object


class CosSin(NamedTuple):
    """Cosine and sine of an angle (arrays of a common shape, or constant floats)."""

    cos: object
    sin: object


def is_structural_zero(value) -> bool:
    """True for the constant ``0.0`` (a Python float), False for arrays and numpy scalars."""
    return type(value) is float and value == 0.0


def const_vec3(values) -> Vec3:
    """Constant vector from 3 numbers (exact zeros become structural zeros)."""
    x, y, z = (float(v) for v in values)
    return Vec3(x, y, z)


def weighted_sum(coefs, comps):
    """``Σ c_k · x_k`` over constant coefficients ``c_k``, skipping the zero terms."""
    acc = None
    for c, x in zip(_floats(coefs), comps, strict=True):
        if c == 0.0 or (type(x) is float and x == 0.0):
            continue
        if acc is None:
            acc = c * x  # a new array (or a float): summed into in place
        elif type(acc) is np.ndarray and type(x) is np.ndarray and acc.shape == x.shape:
            acc += c * x
        else:
            acc = acc + c * x
    return ZERO if acc is None else acc


def _floats(coefs) -> list:
    """The coefficients as Python floats (a constant array's ``tolist``; a list of
    :func:`mat_vec`'s rows is one already)."""
    if type(coefs) is list:
        return coefs
    return coefs.tolist() if type(coefs) is np.ndarray else [float(c) for c in coefs]


def mat_vec(m: np.ndarray, v) -> Vec3:
    """Constant 3×3 matrix ``m`` times the vector ``v``."""
    rows = m.tolist() if type(m) is np.ndarray else m
    return Vec3(weighted_sum(rows[0], v), weighted_sum(rows[1], v), weighted_sum(rows[2], v))


def mul(a, b):
    """``a · b``, a structural zero when either factor is one."""
    if (type(a) is float and a == 0.0) or (type(b) is float and b == 0.0):
        return ZERO
    return a * b


def add(a, b):
    """``a + b`` without adding a structural zero."""
    if type(a) is float and a == 0.0:
        return b
    if type(b) is float and b == 0.0:
        return a
    return a + b


def sub(a, b):
    """``a − b`` without subtracting a structural zero."""
    if type(b) is float and b == 0.0:
        return a
    if type(a) is float and a == 0.0:
        return -b
    return a - b


def vadd(a: Vec3, b: Vec3) -> Vec3:
    """``a + b`` componentwise."""
    return Vec3(add(a.x, b.x), add(a.y, b.y), add(a.z, b.z))


def vadd_new(a: Vec3, b: Vec3) -> Vec3:
    """``a + b`` componentwise, where ``b`` is a new vector of the caller's (a product or a
    cross product nothing else holds): its arrays take the sums in place (``b + a``, the same
    bits as ``a + b``)."""
    out = []
    for x, y in zip(a, b, strict=True):
        if type(x) is np.ndarray and type(y) is np.ndarray and x.shape == y.shape:
            y += x
            out.append(y)
        else:
            out.append(add(x, y))
    return Vec3(*out)


def vscale(k: float, a: Vec3) -> Vec3:
    """Constant ``k`` times ``a`` (a structural zero stays one: ``k · 0.0`` is a float)."""
    return Vec3(k * a.x, k * a.y, k * a.z)


def _diff_of_products(a, b, c, d):
    """``a·b − c·d`` as :func:`sub` of :func:`mul` computes it (the difference written into
    the first product when both are arrays of one shape)."""
    left, right = mul(a, b), mul(c, d)
    if type(left) is np.ndarray and type(right) is np.ndarray and left.shape == right.shape:
        left -= right
        return left
    return sub(left, right)


def cross(a: Vec3, b: Vec3) -> Vec3:
    """Cross product ``a × b``."""
    return Vec3(
        _diff_of_products(a.y, b.z, a.z, b.y),
        _diff_of_products(a.z, b.x, a.x, b.z),
        _diff_of_products(a.x, b.y, a.y, b.x),
    )


def norm(v: Vec3):
    """Euclidean norm ``sqrt(x² + y² + z²)`` of array components."""
    out = v.x * v.x  # summed and rooted in place
    out += v.y * v.y
    out += v.z * v.z
    return np.sqrt(out, out=out) if type(out) is np.ndarray else np.sqrt(out)


# --------------------------------------------------------------------------------------------
# Turns about the coordinate axes (the joint rotations of the kernels)


def turn(t: CosSin, x, y):
    """Counter-clockwise planar turn of ``(x, y)`` by the angle ``t``."""
    c, s = t
    if (
        type(c) is np.ndarray
        and type(s) is np.ndarray
        and type(x) is np.ndarray
        and type(y) is np.ndarray
        and c.shape == s.shape == x.shape == y.shape
    ):
        u = c * x  # the same operations, into three new arrays instead of six
        tmp = s * y
        u -= tmp
        v = s * x
        np.multiply(c, y, out=tmp)
        v += tmp
        return u, v
    return _diff_of_products(c, x, s, y), add(mul(s, x), mul(c, y))


def inverse(t: CosSin) -> CosSin:
    """The angle ``-t``."""
    return CosSin(t.cos, -t.sin)


def rz(t: CosSin, v: Vec3) -> Vec3:
    """``Rz(t) · v``."""
    x, y = turn(t, v.x, v.y)
    return Vec3(x, y, v.z)


def rz_t(t: CosSin, v: Vec3) -> Vec3:
    """``Rz(t)ᵀ · v``."""
    return rz(inverse(t), v)


def ry(t: CosSin, v: Vec3) -> Vec3:
    """``Ry(t) · v`` (the turn takes z towards x)."""
    z, x = turn(t, v.z, v.x)
    return Vec3(x, v.y, z)


def ry_t(t: CosSin, v: Vec3) -> Vec3:
    """``Ry(t)ᵀ · v``."""
    return ry(inverse(t), v)
