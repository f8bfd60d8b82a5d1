<?xml version="1.0" encoding="UTF-8"?>
<!--
  THANK YOU, American Sign Language (ASL) (thesis figure 5.1.2).  The right flat hand, palm
  toward the face, touches the chin with the fingertips (the B hand: fingers together,
  thumb along the index), then moves forward and down toward
  the person thanked, ending palm up.  A smile goes with it in ASL; H-Anim has no smile, so
  the head gives a small nod instead.
  Written by the Gebaar authors.
-->
<signstep>
  <head><start action="thank_you"/></head>
  <library name="asl">
    <action name="thank_you">
      <seq>
        <!-- Bring the flat hand up to the chin. -->
        <par>
          <turn part="r_shoulder"><rotation axis="y" angle="0.46"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="x" angle="-0.64"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-2.44"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="-1.1"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="z" angle="0.8"/><speed value="intermedia"/></turn>
          <!-- A flat B hand: the fingers together, the thumb along the index. -->
          <turn part="r_index1"><rotation axis="x" angle="0.05"/><speed value="intermedia"/></turn>
          <turn part="r_ring1"><rotation axis="x" angle="-0.05"/><speed value="intermedia"/></turn>
          <turn part="r_pinky1"><rotation axis="x" angle="-0.11"/><speed value="intermedia"/></turn>
        </par>
        <hold><time value="0.2" unit="second"/></hold>
        <!-- Forward and down, turning the palm up; a small nod.  The forearm twists about its
             own axis as it ends (the elbow flexed by 1.19 rad: axis 0 cos1.19 -sin1.19). -->
        <par>
          <turn part="r_shoulder"><rotation axis="y" angle="-0.25"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="x" angle="-0.1"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="1.25"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="-0.45"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="0 0.3717 -0.9284" angle="-0.8"/><speed value="intermedia"/></turn>
          <seq>
            <turn part="skullbase"><rotation axis="x" angle="0.15"/><speed value="fast"/></turn>
            <turn part="skullbase"><rotation axis="x" angle="-0.15"/><speed value="fast"/></turn>
          </seq>
        </par>
        <hold><time value="0.3" unit="second"/></hold>
      </seq>
    </action>
  </library>
</signstep>
