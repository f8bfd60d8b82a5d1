<?xml version="1.0" encoding="UTF-8"?>
<!--
  YES, American Sign Language (ASL).  The right hand makes a fist (the S handshape) in front
  of the shoulder and nods up and down at the wrist, like a head nodding; the head nods too.
  Written by the Gebaar authors.
-->
<signstep>
  <head><start action="yes"/></head>
  <library name="asl">
    <action name="yes">
      <seq>
        <!-- Raise the forearm and close the fist. -->
        <par>
          <turn part="r_shoulder"><rotation axis="x" angle="-0.45"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="z" angle="0.15"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-1.6"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="-0.5"/><speed value="intermedia"/></turn>
          <turn part="r_index1"><rotation axis="z" angle="1.4"/><speed value="intermedia"/></turn>
          <turn part="r_index2"><rotation axis="z" angle="1.6"/><speed value="intermedia"/></turn>
          <turn part="r_index3"><rotation axis="z" angle="1.0"/><speed value="intermedia"/></turn>
          <turn part="r_middle1"><rotation axis="z" angle="1.4"/><speed value="intermedia"/></turn>
          <turn part="r_middle2"><rotation axis="z" angle="1.6"/><speed value="intermedia"/></turn>
          <turn part="r_middle3"><rotation axis="z" angle="1.0"/><speed value="intermedia"/></turn>
          <turn part="r_ring1"><rotation axis="z" angle="1.4"/><speed value="intermedia"/></turn>
          <turn part="r_ring2"><rotation axis="z" angle="1.6"/><speed value="intermedia"/></turn>
          <turn part="r_ring3"><rotation axis="z" angle="1.0"/><speed value="intermedia"/></turn>
          <turn part="r_pinky1"><rotation axis="z" angle="1.4"/><speed value="intermedia"/></turn>
          <turn part="r_pinky2"><rotation axis="z" angle="1.6"/><speed value="intermedia"/></turn>
          <turn part="r_pinky3"><rotation axis="z" angle="1.0"/><speed value="intermedia"/></turn>
          <!-- The S hand: the thumb across the front of the curled fingers, not up. -->
          <turn part="r_thumb1"><rotation axis="z" angle="-0.22"/><speed value="intermedia"/></turn>
          <turn part="r_thumb1"><rotation axis="x" angle="0.73"/><speed value="intermedia"/></turn>
          <turn part="r_thumb2"><rotation axis="z" angle="1.39"/><speed value="intermedia"/></turn>
          <turn part="r_thumb3"><rotation axis="z" angle="1.39"/><speed value="intermedia"/></turn>
        </par>
        <!-- Nod twice: the wrist and the head together. -->
        <par>
          <turn part="r_wrist"><rotation axis="x" angle="0.5"/><speed value="fast"/></turn>
          <turn part="skullbase"><rotation axis="x" angle="0.25"/><speed value="fast"/></turn>
        </par>
        <par>
          <turn part="r_wrist"><rotation axis="x" angle="-0.5"/><speed value="fast"/></turn>
          <turn part="skullbase"><rotation axis="x" angle="-0.25"/><speed value="fast"/></turn>
        </par>
        <par>
          <turn part="r_wrist"><rotation axis="x" angle="0.5"/><speed value="fast"/></turn>
          <turn part="skullbase"><rotation axis="x" angle="0.25"/><speed value="fast"/></turn>
        </par>
        <par>
          <turn part="r_wrist"><rotation axis="x" angle="-0.5"/><speed value="fast"/></turn>
          <turn part="skullbase"><rotation axis="x" angle="-0.25"/><speed value="fast"/></turn>
        </par>
      </seq>
    </action>
  </library>
</signstep>
