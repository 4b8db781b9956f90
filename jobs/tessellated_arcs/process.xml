<?xml version="1.0" encoding="UTF-8"?>
<!-- Contour finishing of a boss with 20 mm corner arcs tessellated in 2 deg facets, in C45,
     with the cell's D8 four-tooth cutter: v_c = 60 m/min (2400 1/min), f_z = 0.04 mm
     (384 mm/min), a_p = 5 mm (the boss height), a_e = 0.5 mm, climb milling. The cutter centre
     runs 4 mm (its radius) to the left of the boss's base edges (-y of the process frame), so
     the boss lies on the +y side: climb milling with a clockwise spindle. The tool-centre path
     follows the arcs at 24 mm radius. Format: docs/job-format.md. -->
<Process name="Milling" type="Edge" mode="climb">
  <Parameter name="SpindleSpeed" unit="1/min" min="500" max="15000" default="2400"/>
  <Parameter name="FeedRate" unit="mm/min" min="50" max="2000" default="384"/>
  <Parameter name="DeepCut" unit="mm" default="5"/>
  <Parameter name="NrToolTeeth" unit="" default="4"/>
  <Parameter name="ToolDiameter" unit="mm" default="8"/>
  <Parameter name="RadialEngagement" unit="mm" default="0.5"/>
  <Parameter name="EnteringFeedRate" unit="mm/min" default="100"/>
  <ProcessFrameConstraints>
    <GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="-4"/>
    <GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"/>
    <GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>
    <GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>
  </ProcessFrameConstraints>
</Process>
