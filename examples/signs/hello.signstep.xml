<?xml version="1.0" encoding="UTF-8"?>
<!--
  HELLO, American Sign Language (ASL), the salute form.  The right flat hand, palm forward,
  starts at the side of the forehead and moves out and away from the head.
  Written by the Gebaar authors.
-->
<signstep>
  <head><start action="hello"/><set_tempo value="0.9"/></head>
  <library name="asl">
    <action name="hello">
      <seq>
        <!-- Raise the hand to the temple, palm forward: the upper arm goes out to the side,
             turns about its length so the bent forearm points up, and the hand meets the
             side of the forehead. -->
        <par>
          <turn part="r_shoulder"><rotation axis="z" angle="-1.25"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="x" angle="-1.1"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-2.6"/><speed value="intermedia"/></turn>
        </par>
        <!-- Salute outward: the upper arm swings out and the elbow opens a little. -->
        <par>
          <turn part="r_shoulder"><rotation axis="z" angle="-0.35"/><speed value="fast"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="0.5"/><speed value="fast"/></turn>
        </par>
        <hold><time value="0.3" unit="second"/></hold>
      </seq>
    </action>
  </library>
</signstep>
