"""The RMP space of a milling job: Algorithm 2's DetermineDim and DetermineBounds, and Eq. 7.

The space has the product DoF ``k`` (Algorithm 1) and the process DoF ``δα`` (Eq. 2); the resource
adds none (Eq. 13). Its bounds are ``k ∈ [0, n·l]`` and ``δα ∈ [δα_min, δα_max]`` (Eq. 14).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from rmp.errors import InputError
from rmp.tolerances import OFFSET_MIN_MM

if TYPE_CHECKING:  # pragma: no cover - types only
    from rmp.job.model import Job
    from rmp.process import ProcessModel
    from rmp.product import ProductModel


def determine_dim(product: ProductModel, process: ProcessModel, resource=None) -> int:
    """Eq. 13: dim_RMP = dim_product + dim_process + dim_resource.

    The product contributes its path parameter k (Algorithm 1), the process its free rotation
    about the tool axis δα (the Range entry of Listing 1), the resource nothing (the robot's
    redundancy is resolved by one fixed arm configuration).
    """
    dim_product = 1 if product.n_edges > 0 else 0
    # the process reader admits exactly one free DoF, the A Range (δα); any other Range is
    # rejected there (rmp.process.listing)
    dim_process = 1
    dim_resource = 0
    if dim_product != 1:
        raise InputError(
            "the RMP space needs the path parameter k: the job selects no edge",
            process.path,
        )
    dim = dim_product + dim_process + dim_resource
    return dim


@dataclass(frozen=True)
class RmpSpace:
    """The 2-D RMP space (k, δα) of a job with the transform f of Eq. 7.

    Attributes
    ----------
    product : ProductModel
        Algorithm 1's T_W^p(k), in the robot base frame.
    process : ProcessModel
        Eq. 2's T_p^proc(δα) and the process force.
    dim : int
        Eq. 13, always 2 here.
    k_min, k_max, dalpha_min_deg, dalpha_max_deg : float
        Eq. 14.
    """

    product: ProductModel
    process: ProcessModel
    dim: int
    k_min: float
    k_max: float
    dalpha_min_deg: float
    dalpha_max_deg: float
    compensation_mm: float = 0.0

    @classmethod
    def from_job(cls, job: Job) -> RmpSpace:
        """Interpret a job (Algorithm 2, lines 1-4)."""
        dim = determine_dim(job.product, job.process)
        k_min, k_max, a_min, a_max = determine_bounds(job.product, job.process)
        comp = float(getattr(job, "compensation_mm", 0.0))
        return cls(job.product, job.process, dim, k_min, k_max, a_min, a_max, comp)

    def process_frames(self, dalpha_deg) -> np.ndarray:
        """``T_p^proc(δα)`` (..., 4, 4) without the Y offset the product model's tool-centre path
        has consumed (``compensation_mm``, :mod:`rmp.product.toolpath`): Eq. 7 keeps X and Z."""
        T = self.process.frames(dalpha_deg)
        if abs(self.compensation_mm) >= OFFSET_MIN_MM:
            T[..., 1, 3] = 0.0
        return T

    def transform(self, k, dalpha_deg) -> np.ndarray:
        """Eq. 7: f(k, δα) = T_W^p(k) · T_p^proc(δα), broadcast over k and δα.

        Parameters
        ----------
        k : array-like, shape (...)
            Path parameter.
        dalpha_deg : array-like, shape (...)
            Tool rotation in degrees, broadcastable against k.

        Returns
        -------
        T_base_tcp : ndarray, shape (..., 4, 4)
            The commanded TCP frame in the robot base frame.
        """
        k, dalpha_deg = np.broadcast_arrays(np.asarray(k, float), np.asarray(dalpha_deg, float))
        return self.product.frames(k) @ self.process_frames(dalpha_deg)

    def grid_transform(self, k, dalpha_deg) -> np.ndarray:
        """Eq. 7 on the grid ``k (n_k,)`` × ``dalpha_deg (n_a,)`` → shape (n_k, n_a, 4, 4)."""
        T_p = self.product.frames(np.asarray(k, float))
        T_proc = self.process_frames(np.asarray(dalpha_deg, float))
        return T_p[:, None] @ T_proc[None, :]


def determine_bounds(
    product: ProductModel, process: ProcessModel
) -> tuple[float, float, float, float]:
    """Eq. 14: ``k ∈ [0, n·l]``, ``δα ∈ [δα_min, δα_max]`` from the process XML's Range."""
    a_min, a_max = float(process.dalpha_min_deg), float(process.dalpha_max_deg)
    if not a_min < a_max:
        raise InputError(
            f"the free rotation range [{a_min:g}, {a_max:g}] deg is empty",
            process.path,
        )
    if a_max - a_min > 360.0 + 1e-9:
        raise InputError(
            f"the free rotation range [{a_min:g}, {a_max:g}] deg spans more than one turn",
            process.path,
        )
    return 0.0, float(product.k_max), a_min, a_max
