<?xml version="1.0" encoding="UTF-8"?>
<!-- Wall finishing in 6061-T6 with the library's D12 three-flute end mill: v_c = 302 m/min
     (8000 1/min), f_z = 0.05 mm (1200 mm/min), a_p = 5 mm (the pocket depth), a_e = 0.3 mm,
     climb milling. The cutter centre runs 6 mm (its radius) to the left of the pocket's floor
     edges (-y of the process frame: inside the pocket), so the wall lies on the +y side: climb
     milling with a clockwise spindle. Format: docs/job-format.md. -->
<Process name="Milling" type="Edge" mode="climb">
  <Parameter name="SpindleSpeed" unit="1/min" min="500" max="15000" default="8000"/>
  <Parameter name="FeedRate" unit="mm/min" min="50" max="3000" default="1200"/>
  <Parameter name="DeepCut" unit="mm" default="5"/>
  <Parameter name="NrToolTeeth" unit="" default="3"/>
  <Parameter name="ToolDiameter" unit="mm" default="12"/>
  <Parameter name="RadialEngagement" unit="mm" default="0.3"/>
  <Parameter name="EnteringFeedRate" unit="mm/min" default="300"/>
  <ProcessFrameConstraints>
    <GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="-6"/>
    <GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"/>
    <GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>
    <GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>
  </ProcessFrameConstraints>
</Process>
