<?xml version="1.0" encoding="UTF-8"?>
<!-- A 1 mm deep slot along the floor edges of the plate's pocket with the cell's D8 four-tooth
     cutter in 6061-T6: 10000 1/min, 1000 mm/min, free rotation about the tool axis in
     [-180, 180] deg. Format: docs/job-format.md. -->
<Process name="Milling" type="Edge">
  <Parameter name="SpindleSpeed" unit="1/min" min="5000" max="15000" default="10000"/>
  <Parameter name="FeedRate" unit="mm/min" min="500" max="1500" default="1000"/>
  <Parameter name="DeepCut" unit="mm" default="1"/>
  <Parameter name="NrToolTeeth" unit="" default="4"/>
  <Parameter name="ToolDiameter" unit="mm" default="8"/>
  <Parameter name="EnteringFeedRate" unit="mm/min" default="200"/>
  <ProcessFrameConstraints>
    <GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"/>
    <GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>
    <GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>
  </ProcessFrameConstraints>
</Process>
