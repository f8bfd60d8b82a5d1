<?xml version="1.0" encoding="UTF-8"?>
<!--
  WEIGHT, South African Sign Language (SASL) (thesis §5.1.1, figure 5.1.1).  Both flat hands,
  palms up, in front of the body move alternately up and down, like the pans of a scale.
  The manual part is the same as MAYBE; only the non-manual part differs.
  Written by the Gebaar authors.
-->
<signstep>
  <head><start action="weight" library="sasl"/><set_tempo value="0.8"/></head>
  <library name="sasl">
    <action name="weight">
      <seq>
        <!-- Forearms forward, palms up. -->
        <par>
          <turn part="l_shoulder"><rotation axis="x" angle="-0.25"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="x" angle="-0.25"/><speed value="intermedia"/></turn>
          <turn part="l_elbow"><rotation axis="x" angle="-1.45"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-1.45"/><speed value="intermedia"/></turn>
          <turn part="l_wrist"><rotation axis="y" angle="1.45"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="-1.45"/><speed value="intermedia"/></turn>
        </par>
        <!-- Left up, right down; then the other way; twice. -->
        <par>
          <turn part="l_elbow"><rotation axis="x" angle="-0.3"/><speed value="fast"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="0.3"/><speed value="fast"/></turn>
        </par>
        <par>
          <turn part="l_elbow"><rotation axis="x" angle="0.6"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-0.6"/><speed value="intermedia"/></turn>
        </par>
        <par>
          <turn part="l_elbow"><rotation axis="x" angle="-0.6"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="0.6"/><speed value="intermedia"/></turn>
        </par>
        <par>
          <turn part="l_elbow"><rotation axis="x" angle="0.3"/><speed value="fast"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-0.3"/><speed value="fast"/></turn>
        </par>
        <hold><time value="0.3" unit="second"/></hold>
      </seq>
    </action>
  </library>
</signstep>
