<?xml version="1.0" encoding="UTF-8"?>
<!--
  NO, American Sign Language (ASL).  In front of the right shoulder the extended index and
  middle fingers snap down onto the thumb, twice, while the head shakes.
  Written by the Gebaar authors.
-->
<signstep>
  <head><start action="no"/></head>
  <library name="asl">
    <action name="no">
      <seq>
        <!-- Raise the hand, palm forward-down; ring and pinky curl, index and middle stay out. -->
        <par>
          <turn part="r_shoulder"><rotation axis="x" angle="-0.5"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-1.7"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="-0.9"/><speed value="intermedia"/></turn>
          <turn part="r_ring1"><rotation axis="z" angle="1.4"/><speed value="intermedia"/></turn>
          <turn part="r_ring2"><rotation axis="z" angle="1.6"/><speed value="intermedia"/></turn>
          <turn part="r_pinky1"><rotation axis="z" angle="1.4"/><speed value="intermedia"/></turn>
          <turn part="r_pinky2"><rotation axis="z" angle="1.6"/><speed value="intermedia"/></turn>
          <!-- The thumb comes forward under the index and middle fingers, to meet them. -->
          <turn part="r_thumb1"><rotation axis="z" angle="0.35"/><speed value="intermedia"/></turn>
          <turn part="r_thumb2"><rotation axis="z" angle="0.3"/><speed value="intermedia"/></turn>
        </par>
        <!-- Snap shut and open, twice, with the head shaking left and right. -->
        <par>
          <seq>
            <par>
              <turn part="r_index1"><rotation axis="z" angle="1.3"/><speed value="very_fast"/></turn>
              <turn part="r_middle1"><rotation axis="z" angle="1.3"/><speed value="very_fast"/></turn>
            </par>
            <par>
              <turn part="r_index1"><rotation axis="z" angle="-1.3"/><speed value="very_fast"/></turn>
              <turn part="r_middle1"><rotation axis="z" angle="-1.3"/><speed value="very_fast"/></turn>
            </par>
            <par>
              <turn part="r_index1"><rotation axis="z" angle="1.3"/><speed value="very_fast"/></turn>
              <turn part="r_middle1"><rotation axis="z" angle="1.3"/><speed value="very_fast"/></turn>
            </par>
          </seq>
          <seq>
            <turn part="skullbase"><rotation axis="y" angle="0.35"/><speed value="very_fast"/></turn>
            <turn part="skullbase"><rotation axis="y" angle="-0.7"/><speed value="fast"/></turn>
            <turn part="skullbase"><rotation axis="y" angle="0.35"/><speed value="very_fast"/></turn>
          </seq>
        </par>
        <hold><time value="0.3" unit="second"/></hold>
      </seq>
    </action>
  </library>
</signstep>
