<?xml version="1.0" encoding="UTF-8"?>
<!-- A slot 8 mm wide and 6 mm deep through a C45 bar, milled with the cell's D8 four-tooth slot
     drill in three passes of 2 mm (TotalDepth 6 mm, at most DeepCut = 2 mm per pass), a_e = d.
     Feed per tooth 0.03 mm at 2400 1/min gives v_f = 0.03 x 4 x 2400 = 288 mm/min. Each pass
     enters on a 5 deg ramp along the slot at the entering feed (ramp length 2 / tan 5 deg =
     22.86 mm) and goes back over the ramp at the pass depth before it mills the slot; it leaves
     straight up. The selected edge is the slot floor's edge at y = -4 mm; the cutter centre runs
     on the centre line y = 0, 4 mm beside it (-4 mm along the process frame's y).
     Format: docs/job-format.md. -->
<Process name="Milling" type="Edge">
  <Parameter name="SpindleSpeed" unit="1/min" min="500" max="15000" default="2400"/>
  <Parameter name="FeedPerTooth" unit="mm" default="0.03"/>
  <Parameter name="DeepCut" unit="mm" default="2"/>
  <Parameter name="TotalDepth" unit="mm" default="6"/>
  <Parameter name="NrToolTeeth" unit="" default="4"/>
  <Parameter name="ToolDiameter" unit="mm" default="8"/>
  <Parameter name="EnteringFeedRate" unit="mm/min" default="100"/>
  <Parameter name="LeadIn" unit="" default="ramp"/>
  <Parameter name="LeadOut" unit="" default="none"/>
  <Parameter name="RampAngle" unit="degree" default="5"/>
  <ProcessFrameConstraints>
    <GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="-4"/>
    <GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" value="0"/>
    <GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"/>
    <GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>
    <GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>
  </ProcessFrameConstraints>
</Process>
