"""Process model (paper section 4.2): process XML, Eq. 2, milling force, materials."""

from rmp.process.force import (
    engagement_angle_deg,
    engagement_arc_rad,
    feed_frame,
    feed_per_tooth,
    force_in_base,
    kienzle_kc,
    mean_chip_thickness,
    mean_force_vector,
    tangential_force,
    tooth_force,
)
from rmp.process.listing import (
    GeoParameter,
    Parameter,
    ProcessDescription,
    read_process_xml,
)
from rmp.process.materials import Material, find_material, load_materials
from rmp.process.model import (
    EntryPlan,
    ProcessModel,
    build_process_model,
    load_process,
    pass_process,
)

__all__ = [
    "EntryPlan",
    "pass_process",
    "GeoParameter",
    "Material",
    "Parameter",
    "ProcessDescription",
    "ProcessModel",
    "build_process_model",
    "engagement_angle_deg",
    "engagement_arc_rad",
    "feed_frame",
    "feed_per_tooth",
    "find_material",
    "force_in_base",
    "kienzle_kc",
    "load_materials",
    "load_process",
    "mean_chip_thickness",
    "mean_force_vector",
    "read_process_xml",
    "tangential_force",
    "tooth_force",
]
