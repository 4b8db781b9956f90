<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE Process [<!ENTITY speed SYSTEM "../cells/materials.toml">]>
<Process name="Milling" type="Edge">
  <Parameter name="SpindleSpeed" unit="1/min" default="&speed;"/>
</Process>
