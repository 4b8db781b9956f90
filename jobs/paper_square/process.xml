<?xml version="1.0" encoding="UTF-8"?>
<!-- The paper's experiment (section 6.2): solid carbide slot drill D8, four teeth, 1000 rev/min,
     feed 0.005 m/s, entering feed 0.001 m/s, 1 mm deep slot (a_e = d), free rotation
     about the tool axis in [-180, 180] deg. Structure of Listing 1; format: docs/job-format.md. -->
<Process name="Milling" type="Edge">
  <Parameter name="SpindleSpeed" unit="1/min" min="500" max="15000" default="1000"/>
  <Parameter name="FeedRate" unit="m/s" default="0.005"/>
  <Parameter name="DeepCut" unit="mm" default="1"/>
  <Parameter name="NrToolTeeth" unit="" default="4"/>
  <Parameter name="ToolDiameter" unit="mm" default="8"/>
  <Parameter name="EnteringFeedRate" unit="m/s" default="0.001"/>
  <ProcessFrameConstraints>
    <GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" min="0" max="0" value="0"/>
    <GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"/>
    <GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>
    <GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>
  </ProcessFrameConstraints>
</Process>
