<?xml version="1.0" encoding="UTF-8"?>
<!--
  DON'T KNOW, American Sign Language (ASL).  The right flat hand touches the forehead with
  the fingertips (KNOW), then moves away out to the side, the palm turning down, as the head
  shakes slightly and the shoulders shrug.
  Written by the Gebaar authors.
-->
<signstep>
  <head><start action="dont_know"/></head>
  <library name="asl">
    <action name="dont_know">
      <seq>
        <!-- Fingertips to the forehead. -->
        <par>
          <turn part="r_shoulder"><rotation axis="y" angle="0.2"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="x" angle="-1.3"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="z" angle="-0.2"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-2.3"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="-0.6"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="z" angle="0.2"/><speed value="intermedia"/></turn>
        </par>
        <hold><time value="0.15" unit="second"/></hold>
        <!-- Away from the head, palm turning down, with a shrug and a shake. -->
        <par>
          <turn part="r_shoulder"><rotation axis="y" angle="-0.9"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="x" angle="0.5"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="0.7"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="1.3"/><speed value="intermedia"/></turn>
          <seq>
            <par>
              <turn part="l_sternoclavicular"><rotation axis="z" angle="0.2"/><speed value="fast"/></turn>
              <turn part="r_sternoclavicular"><rotation axis="z" angle="-0.2"/><speed value="fast"/></turn>
              <turn part="skullbase"><rotation axis="y" angle="0.2"/><speed value="fast"/></turn>
            </par>
            <par>
              <turn part="l_sternoclavicular"><rotation axis="z" angle="-0.2"/><speed value="fast"/></turn>
              <turn part="r_sternoclavicular"><rotation axis="z" angle="0.2"/><speed value="fast"/></turn>
              <turn part="skullbase"><rotation axis="y" angle="-0.2"/><speed value="fast"/></turn>
            </par>
          </seq>
        </par>
        <hold><time value="0.3" unit="second"/></hold>
      </seq>
    </action>
  </library>
</signstep>
