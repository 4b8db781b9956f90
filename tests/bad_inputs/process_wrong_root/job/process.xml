<?xml version="1.0" encoding="UTF-8"?>
<Job name="Milling" type="Edge">
  <Parameter name="SpindleSpeed" unit="1/min" default="1000"/>
</Job>
