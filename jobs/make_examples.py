"""Write the workpiece STLs of the example jobs, reproducibly: ``python jobs/make_examples.py``.

Each part is a prismatic block (flat bottom at z = 0, a planar top face that may be inclined)
with a polygonal pocket sunk into, or a boss raised from, its top face. The meshes are built
triangle by triangle and checked (closed, consistently wound, positive volume, exact top-face
area) before they are written as binary STL with trimesh. Like CAD exports, the long straight
edges are split into several collinear triangle edges; ``rmp edges`` merges them again.

Parts (mm, in the part's own frame):

* ``paper_square/block.stl`` — ST-37 block 160 x 160 x 60 with an 86 x 86 mm, 1 mm deep square
  pocket in the top face; the pocket floor edges are the paper's square A-B-C-D (section 6.2).
* ``hex_boss/plate.stl`` — C45 plate 240 x 200 x 25 with a hexagonal boss (60 mm sides,
  5 mm high) to be contour-milled.
* ``inclined_pocket/wedge.stl`` — 6061-T6 wedge 160 x 120, 40 mm high at x = −80 and 100 mm at
  x = +80 (top face inclined atan(60/160) = 20.56°), with an 80 x 60 mm, 1 mm deep pocket in
  the inclined face.
* ``multipass_slot/bar.stl`` — C45 bar 120 x 60 x 30 with a straight slot 8 mm wide and 6 mm
  deep along x through its whole length (floor at z = 24, walls at y = ±4), milled in three
  passes of 2 mm by a D8 slot drill on the centre line y = 0.
* ``clamped_plate/plate.stl`` — aluminium plate 220 x 180 x 20 with a 100 x 60 mm, 1 mm deep
  rectangular pocket; the job clamps it with a strap clamp beside the pocket (a box fixture of
  the job, not part of the mesh).
* ``pocket_wall/block.stl`` — block 160 x 160 x 60 with a 100 x 80 mm, 5 mm deep pocket whose
  vertical corners are fillets of 10 mm radius in 5° facets; the wall is finished with a D12
  cutter (tool-centre path: 88 x 68 with 4 mm corner arcs).
* ``tessellated_arcs/plate.stl`` — plate 200 x 160 x 25 with a 120 x 80 mm, 5 mm high boss whose
  corners are rounded with 20 mm radius in 2° facets; contour-milled outside with the D8 cutter
  (tool-centre path: 128 x 88 with 24 mm corner arcs).

The jobs ``pocket_wall`` and ``tessellated_arcs`` select their many facet edges by Start and End;
their ``job.aml`` is written here too (:func:`write_facet_job`).
"""

# ruff: noqa: E501 - the job template below is AutomationML written out as it is shipped
from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent


def _subdivide(poly: np.ndarray, pieces: int) -> np.ndarray:
    """Insert ``pieces - 1`` collinear points on every side of a closed polygon (n, d)."""
    out = []
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        for t in np.arange(pieces) / pieces:
            out.append(a + t * (b - a))
    return np.array(out)


def _area(poly2: np.ndarray) -> float:
    x, y = poly2[:, 0], poly2[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _zipper(outer2: np.ndarray, inner2: np.ndarray, centre: np.ndarray):
    """Triangulate the ring between two CCW polygons star-shaped about ``centre``.

    Returns triangles as index pairs (ring, index) with ring 0 = outer, 1 = inner, CCW.
    """

    def ordered(poly):
        ang = np.arctan2(poly[:, 1] - centre[1], poly[:, 0] - centre[0])
        start = int(np.argmin(ang))
        idx = [(start + k) % len(poly) for k in range(len(poly))]
        a = np.unwrap(ang[idx])
        a = a - a[0] + ang[start]
        return idx, a

    oi, oa = ordered(outer2)
    ii, ia = ordered(inner2)
    oi, oa = oi + [oi[0]], np.append(oa, oa[0] + 2 * np.pi)
    ii, ia = ii + [ii[0]], np.append(ia, ia[0] + 2 * np.pi)
    tris = []
    i = j = 0
    while i < len(oi) - 1 or j < len(ii) - 1:
        advance_outer = j == len(ii) - 1 or (i < len(oi) - 1 and oa[i + 1] <= ia[j + 1])
        if advance_outer:
            tris.append(((0, oi[i]), (0, oi[i + 1]), (1, ii[j])))
            i += 1
        else:
            tris.append(((0, oi[i]), (1, ii[j + 1]), (1, ii[j])))
            j += 1
    return tris


def prism_with_feature(
    outer_xy: np.ndarray,
    slope_x: float,
    height_at_origin: float,
    feature_uv: np.ndarray,
    feature_height: float,
    pieces: int = 3,
    centre_uv=None,
) -> trimesh.Trimesh:
    """A prism over ``outer_xy`` (CCW) from z = 0 to the plane z = h0 + slope_x·x, with a
    feature polygon ``feature_uv`` (CCW, in the top plane's u/v coordinates centred on the plane
    point above the origin) raised by ``feature_height`` (> 0: boss) or sunk (< 0: pocket).
    Both polygons must be star-shaped about ``centre_uv`` (default: the feature's vertex mean),
    the centre of the top face's triangulation."""
    outer_xy = _subdivide(np.asarray(outer_xy, float), pieces)
    feature_uv = _subdivide(np.asarray(feature_uv, float), pieces)
    theta = np.arctan(slope_x)
    u = np.array([np.cos(theta), 0.0, np.sin(theta)])
    v = np.array([0.0, 1.0, 0.0])
    n = np.cross(u, v)
    o = np.array([0.0, 0.0, height_at_origin])

    n_out, n_in = len(outer_xy), len(feature_uv)
    bottom = np.column_stack([outer_xy, np.zeros(n_out)])
    top = np.column_stack([outer_xy, height_at_origin + slope_x * outer_xy[:, 0]])
    rim = o + feature_uv[:, :1] * u + feature_uv[:, 1:] * v
    inner = rim + feature_height * n
    # fan centres for the bottom and the pocket floor / boss top (no zero-area triangles)
    centres = np.array([bottom.mean(axis=0), inner.mean(axis=0)])
    verts = np.vstack([bottom, top, rim, inner, centres])
    B, T, R, F = 0, n_out, 2 * n_out, 2 * n_out + n_in
    CB, CF = F + n_in, F + n_in + 1

    faces = []
    for i in range(n_out):  # bottom, facing -z
        faces.append((CB, B + (i + 1) % n_out, B + i))
    for i in range(n_out):  # sides
        j = (i + 1) % n_out
        faces += [(B + i, B + j, T + j), (B + i, T + j, T + i)]
    top_uv = np.column_stack([(top - o) @ u, (top - o) @ v])
    centre = feature_uv.mean(axis=0) if centre_uv is None else np.asarray(centre_uv, float)
    for tri in _zipper(top_uv, feature_uv, centre):
        faces.append(tuple((T if ring == 0 else R) + k for ring, k in tri))
    for i in range(n_in):  # feature walls: into a pocket / out of a boss (sign of the height)
        j = (i + 1) % n_in
        faces += [(R + i, R + j, F + j), (R + i, F + j, F + i)]
    for i in range(n_in):  # pocket floor / boss top, facing +n
        faces.append((CF, F + i, F + (i + 1) % n_in))

    mesh = trimesh.Trimesh(verts, np.array(faces), process=False)
    # checks: no sliver, closed, consistently wound, outward, exact top-face area
    top_faces = np.flatnonzero(mesh.face_normals @ n > 1 - 1e-9)
    top_level = (mesh.triangles_center[top_faces] - o) @ n
    ring = np.abs(top_level) < 1e-6
    expected = _area(top_uv) - _area(feature_uv)
    checks = {
        "a zero-area triangle": mesh.area_faces.min() > 1e-3,
        "not a closed, consistently wound solid": mesh.is_watertight and mesh.is_winding_consistent,
        "inside-out": mesh.volume > 0,
        "top face area wrong": abs(mesh.area_faces[top_faces[ring]].sum() - expected)
        < 1e-6 * expected,
    }
    for what, ok in checks.items():
        if not ok:
            raise RuntimeError(f"generated mesh is bad: {what}")
    return mesh


def regular_polygon(n: int, radius: float, phase_deg: float = 0.0) -> np.ndarray:
    a = np.radians(phase_deg + 360.0 * np.arange(n) / n)
    return radius * np.column_stack([np.cos(a), np.sin(a)])


def rectangle(sx: float, sy: float) -> np.ndarray:
    return np.array([[-sx / 2, -sy / 2], [sx / 2, -sy / 2], [sx / 2, sy / 2], [-sx / 2, sy / 2]])


def through_slot(length: float, width: float, height: float, slot_w: float, slot_d: float):
    """A bar ``length`` (x) × ``width`` (y) × ``height`` (z), centred on x = y = 0 with its
    bottom at z = 0, with a slot ``slot_w`` wide and ``slot_d`` deep along x through it."""
    w, sw, h, f = width / 2, slot_w / 2, height, height - slot_d
    # cross-section in (y, z), counter-clockwise, and its triangulation (no T-junctions)
    yz = np.array([[-w, 0], [w, 0], [w, h], [sw, h], [sw, f], [-sw, f], [-sw, h], [-w, h]])
    cap = [(0, 1, 4), (1, 2, 3), (1, 3, 4), (0, 4, 5), (0, 5, 6), (0, 6, 7)]
    n = len(yz)
    x0, x1 = -length / 2, length / 2
    verts = np.vstack([np.column_stack([np.full(n, x), yz]) for x in (x0, x1)])
    faces = [(a, c, b) for a, b, c in cap]  # the x0 end faces -x
    faces += [(n + a, n + b, n + c) for a, b, c in cap]  # the x1 end faces +x
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]
    mesh = trimesh.Trimesh(verts, np.array(faces), process=False)
    expected = length * (width * height - slot_w * slot_d)
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
            and abs(mesh.volume - expected) < 1e-6 * expected):  # fmt: skip
        raise RuntimeError("generated mesh is bad: not a closed, outward solid of its volume")
    return mesh


def rounded_rectangle(sx: float, sy: float, r: float, step_deg: float) -> np.ndarray:
    """CCW rectangle ``sx`` x ``sy`` centred at 0 with corner arcs of radius ``r`` tessellated in
    ``step_deg`` facets (vertices on the arcs, the tangent points included), shape (m, 2)."""
    centres = [(sx / 2 - r, sy / 2 - r), (r - sx / 2, sy / 2 - r), (r - sx / 2, r - sy / 2),
               (sx / 2 - r, r - sy / 2)]  # fmt: skip
    n = int(round(90.0 / step_deg))
    out = []
    for q, (cx, cy) in enumerate(centres):
        a = np.radians(90.0 * q + step_deg * np.arange(n + 1))
        out.append(np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)]))
    return np.vstack(out)


#: The facet jobs: part, contour (CCW, STL x/y), contour height z, traversal, job text fields.
FACET_JOBS = {
    "pocket_wall": dict(
        stl="block.stl", z=55.0, reverse=False,
        contour=lambda: rounded_rectangle(100, 80, 10, 5),
        title="Finish the wall of a filleted pocket (R10 corners) with a D12 cutter",
        comment="Wall finishing of a 100 x 80 mm, 5 mm deep pocket with vertical corner fillets of "
        "10 mm radius (5 deg facets) in a 6061-T6 block, with the D12 tool of the library: the "
        "path is the pocket's floor edges, counter-clockwise seen from above; the process frame "
        "puts the cutter centre 6 mm inside the pocket (its radius), so the tool-centre path has "
        "4 mm arcs in the corners.",
        frame=(2300, 1500, 700), material="6061-T6", tool="tools/milling_spindle_offaxis_d12.toml",
    ),
    "tessellated_arcs": dict(
        stl="plate.stl", z=20.0, reverse=True,
        contour=lambda: rounded_rectangle(120, 80, 20, 2),
        title="Contour of a boss with tessellated 20 mm corner arcs",
        comment="Contour finishing of a 120 x 80 mm boss, 5 mm high, with corners rounded to "
        "20 mm radius in 2 deg facets, on a C45 plate, with the cell's D8 cutter: the path is the "
        "boss's base edges, clockwise seen from above, the cutter centre 4 mm outside them.",
        frame=(2200, 1850, 700), material="C45 annealed", tool=None,
    ),
}  # fmt: skip

_JOB_HEAD = """<?xml version="1.0" encoding="UTF-8"?>
<!-- {comment} Written by jobs/make_examples.py. Format: docs/job-format.md. -->
<CAEXFile xmlns="http://www.dke.de/CAEX" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          SchemaVersion="3.0" FileName="job.aml"
          xsi:schemaLocation="http://www.dke.de/CAEX CAEX_ClassModel_V.3.0.xsd">
  <SuperiorStandardVersion>AutomationML 2.10</SuperiorStandardVersion>
  <SourceDocumentInformation OriginName="rmp" OriginID="rmp" OriginVersion="0.1.0"
                             LastWritingDateTime="2025-01-15T00:00:00"
                             OriginProjectTitle="{title}"/>
  <InstanceHierarchy Name="Jobs">
    <InternalElement ID="job" Name="{name}">
      <Description>{title}</Description>
      <Attribute Name="PlanningSettings">
        <Attribute Name="l" AttributeDataType="xs:int"><Value>100</Value></Attribute>
        <Attribute Name="DalphaStep" Unit="deg" AttributeDataType="xs:double"><Value>1</Value></Attribute>
        <Attribute Name="MaxRotationRate" Unit="deg/mm" AttributeDataType="xs:double"><Value>2</Value></Attribute>
        <Attribute Name="SmoothAngle" Unit="deg" AttributeDataType="xs:double"><Value>10</Value></Attribute>
        <Attribute Name="ChordTolerance" Unit="mm" AttributeDataType="xs:double"><Value>0.01</Value></Attribute>
      </Attribute>
      <InternalElement ID="cell" Name="Cell">
        <ExternalInterface Name="CellModel" ID="cell_ref"
            RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/ExternalDataConnector/ExternalDataReference">
          <Attribute Name="refURI" AttributeDataType="xs:anyURI"><Value>kr270_milling/cell.aml</Value></Attribute>
          <Attribute Name="MIMEType" AttributeDataType="xs:string"><Value>model/vnd.automationml+xml</Value></Attribute>
        </ExternalInterface>
        <ExternalInterface Name="PPR" ID="cell_ppr" RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/PPRConnector"/>
{tool}        <RoleRequirements RefBaseRoleClassPath="AutomationMLBaseRoleClassLib/AutomationMLBaseRole/Resource"/>
      </InternalElement>
      <InternalElement ID="workpiece" Name="Workpiece">
        <Attribute Name="Frame" RefAttributeType="AutomationMLBaseAttributeTypeLib/Frame">
          <Attribute Name="x" Unit="mm" AttributeDataType="xs:double"><Value>{fx:g}</Value></Attribute>
          <Attribute Name="y" Unit="mm" AttributeDataType="xs:double"><Value>{fy:g}</Value></Attribute>
          <Attribute Name="z" Unit="mm" AttributeDataType="xs:double"><Value>{fz:g}</Value></Attribute>
          <Attribute Name="rx" Unit="deg" AttributeDataType="xs:double"><Value>0</Value></Attribute>
          <Attribute Name="ry" Unit="deg" AttributeDataType="xs:double"><Value>0</Value></Attribute>
          <Attribute Name="rz" Unit="deg" AttributeDataType="xs:double"><Value>0</Value></Attribute>
        </Attribute>
        <Attribute Name="FrameReference" AttributeDataType="xs:string"><Value>world</Value></Attribute>
        <Attribute Name="Material" AttributeDataType="xs:string"><Value>{material}</Value></Attribute>
        <Attribute Name="ModelUnit" AttributeDataType="xs:string"><Value>mm</Value></Attribute>
        <ExternalInterface Name="Geometry" ID="workpiece_stl"
            RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/ExternalDataConnector/ExternalDataReference">
          <Attribute Name="refURI" AttributeDataType="xs:anyURI"><Value>{stl}</Value></Attribute>
          <Attribute Name="MIMEType" AttributeDataType="xs:string"><Value>model/stl</Value></Attribute>
        </ExternalInterface>
        <ExternalInterface Name="PPR" ID="workpiece_ppr" RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/PPRConnector"/>
        <InternalElement ID="path" Name="MachiningPath">
          <Attribute Name="FeatureAngle" Unit="deg" AttributeDataType="xs:double"><Value>30</Value></Attribute>
          <Attribute Name="SnapTolerance" Unit="mm" AttributeDataType="xs:double"><Value>0.01</Value></Attribute>
"""
_JOB_TAIL = """        </InternalElement>
        <RoleRequirements RefBaseRoleClassPath="AutomationMLBaseRoleClassLib/AutomationMLBaseRole/Product"/>
      </InternalElement>
      <InternalElement ID="process" Name="Milling">
        <ExternalInterface Name="ProcessDescription" ID="process_xml"
            RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/ExternalDataConnector/ExternalDataReference">
          <Attribute Name="refURI" AttributeDataType="xs:anyURI"><Value>process.xml</Value></Attribute>
          <Attribute Name="MIMEType" AttributeDataType="xs:string"><Value>application/xml</Value></Attribute>
        </ExternalInterface>
        <ExternalInterface Name="PPR" ID="process_ppr" RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/PPRConnector"/>
        <RoleRequirements RefBaseRoleClassPath="AutomationMLBaseRoleClassLib/AutomationMLBaseRole/Process"/>
      </InternalElement>
      <InternalLink Name="process_product" RefPartnerSideA="process:PPR" RefPartnerSideB="workpiece:PPR"/>
      <InternalLink Name="process_resource" RefPartnerSideA="process:PPR" RefPartnerSideB="cell:PPR"/>
    </InternalElement>
  </InstanceHierarchy>
</CAEXFile>
"""
_TOOL = """        <InternalElement ID="job_tool" Name="Tool">
          <ExternalInterface Name="ToolModel" ID="job_tool_ref"
              RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/ExternalDataConnector/ExternalDataReference">
            <Attribute Name="refURI" AttributeDataType="xs:anyURI"><Value>{tool}</Value></Attribute>
            <Attribute Name="MIMEType" AttributeDataType="xs:string"><Value>application/toml</Value></Attribute>
          </ExternalInterface>
          <RoleRequirements RefBaseRoleClassPath="AutomationMLDMIRoleClassLib/DiscManufacturingEquipment/Tool"/>
        </InternalElement>
"""


def _point(name: str, p) -> str:
    rows = "".join(
        f'              <Attribute Name="{c}" Unit="mm" AttributeDataType="xs:double">'
        f"<Value>{v:.6f}</Value></Attribute>\n"
        for c, v in zip("xyz", p, strict=True)
    )
    return f'            <Attribute Name="{name}">\n{rows}            </Attribute>\n'


def write_facet_job(name: str) -> str:
    """The ``job.aml`` of a facet job of :data:`FACET_JOBS`: every contour edge by Start/End."""
    spec = FACET_JOBS[name]
    pts2 = spec["contour"]()
    if spec["reverse"]:
        pts2 = pts2[::-1]
    pts = np.column_stack([pts2, np.full(len(pts2), spec["z"])])
    edges = []
    for i in range(len(pts)):
        a, b = pts[i], pts[(i + 1) % len(pts)]
        edges.append(
            f'          <InternalElement ID="e{i + 1}" Name="e{i + 1}">\n'
            + _point("Start", a)
            + _point("End", b)
            + '            <Attribute Name="MachinedFace" AttributeDataType="xs:string">'
            "<Value>+z</Value></Attribute>\n          </InternalElement>\n"
        )
    tool = "" if spec["tool"] is None else _TOOL.format(tool=spec["tool"])
    fx, fy, fz = spec["frame"]
    head = _JOB_HEAD.format(
        comment=spec["comment"], title=spec["title"], name=name, tool=tool, fx=fx, fy=fy, fz=fz,
        material=spec["material"], stl=spec["stl"],
    )  # fmt: skip
    return head + "".join(edges) + _JOB_TAIL


def parts() -> dict[str, trimesh.Trimesh]:
    """The example workpieces, keyed by their path relative to ``jobs/``."""
    return {
        "paper_square/block.stl": prism_with_feature(
            rectangle(160, 160), 0.0, 60.0, rectangle(86, 86), -1.0
        ),
        "hex_boss/plate.stl": prism_with_feature(
            rectangle(240, 200), 0.0, 25.0, regular_polygon(6, 60.0), 5.0
        ),
        "inclined_pocket/wedge.stl": prism_with_feature(
            rectangle(160, 120), 60.0 / 160.0, 70.0, rectangle(80, 60), -1.0
        ),
        "multipass_slot/bar.stl": through_slot(120.0, 60.0, 30.0, 8.0, 6.0),
        "clamped_plate/plate.stl": prism_with_feature(
            rectangle(220, 180), 0.0, 20.0, rectangle(100, 60), -1.0
        ),
        "pocket_wall/block.stl": prism_with_feature(
            _subdivide(rectangle(160, 160), 16),
            0.0,
            60.0,
            rounded_rectangle(100, 80, 10, 5),
            -5.0,
            pieces=1,
        ),
        "tessellated_arcs/plate.stl": prism_with_feature(
            _subdivide(rectangle(200, 160), 16),
            0.0,
            20.0,
            rounded_rectangle(120, 80, 20, 2),
            5.0,
            pieces=1,
        ),
    }


def main() -> None:
    for rel, mesh in parts().items():
        out = HERE / rel
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(trimesh.exchange.stl.export_stl(mesh))
        print(f"{rel}: {len(mesh.faces)} triangles, volume {mesh.volume:.1f} mm^3")
    for name in FACET_JOBS:
        (HERE / name / "job.aml").write_text(write_facet_job(name), encoding="utf-8")
        print(f"{name}/job.aml")


if __name__ == "__main__":
    main()
