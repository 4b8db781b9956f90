"""Product model (paper section 4.1): STL loading, feature edges, edge selection, Algorithm 1."""

from rmp.product.contour import Sliver, merge_slivers
from rmp.product.features import DEFAULT_FEATURE_ANGLE_DEG, FeatureEdge, feature_edges
from rmp.product.mesh import Mesh
from rmp.product.model import ProductModel, edge_rotation
from rmp.product.selection import (
    DEFAULT_SNAP_TOL_MM,
    MAX_PATH_EDGES,
    EdgeRequest,
    SelectedEdge,
    parse_face,
    select_edges,
)
from rmp.product.stl import MAX_STL_BYTES, MAX_TRIANGLES, load_stl
from rmp.product.toolpath import OffsetError, build_product_model, check_offset_side

__all__ = [
    "DEFAULT_FEATURE_ANGLE_DEG",
    "DEFAULT_SNAP_TOL_MM",
    "EdgeRequest",
    "FeatureEdge",
    "MAX_PATH_EDGES",
    "MAX_STL_BYTES",
    "MAX_TRIANGLES",
    "Mesh",
    "OffsetError",
    "ProductModel",
    "SelectedEdge",
    "Sliver",
    "build_product_model",
    "check_offset_side",
    "edge_rotation",
    "feature_edges",
    "load_stl",
    "merge_slivers",
    "parse_face",
    "select_edges",
]
