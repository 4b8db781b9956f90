<?xml version="1.0" encoding="UTF-8"?>
<!-- The paper's Listing 1 as printed (DeepCut and NrToolTeeth carry its wrong unit mm/min, which
     rmp reads as mm and as a count, with a warning), plus the cutter diameter: a 1 mm deep
     slot with the cell's D8 four-tooth cutter at 10000 1/min and 1000 mm/min.
     Format: docs/job-format.md. -->
<Process name="Milling" type="Edge">
  <Parameter name="SpindleSpeed" unit="1/min" min="5000" max="15000" default="10000"/>
  <Parameter name="FeedRate" unit="mm/min" min="500" max="1500" default="1000"/>
  <Parameter name="DeepCut" unit="mm/min" default="1"/>
  <Parameter name="NrToolTeeth" unit="mm/min" default="4"/>
  <Parameter name="ToolDiameter" unit="mm" default="8"/>
  <ProcessFrameConstraints>
    <GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" min="0" max="0" value="0"/>
    <GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"/>
    <GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>
    <GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>
  </ProcessFrameConstraints>
</Process>
