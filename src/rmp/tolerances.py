"""Named numerical tolerances of rmp, one place for each (lengths in mm, angles in rad unless
the name says ``_DEG``).

Every comparison against a small number in rmp uses a name from here, so a reader sees what the
number means and a change is made once. Sections follow the layers.
"""

from __future__ import annotations

# --- geometry and frames --------------------------------------------------------------------


# --- resource: kinematics, statics, compliance ----------------------------------------------


# --- product, process, job ------------------------------------------------------------------


# --- RMP space and planning -----------------------------------------------------------------


# --- motion, KRL and verification -----------------------------------------------------------
