<?xml version="1.0" encoding="UTF-8"?>
<!--
  MAYBE, South African Sign Language (SASL) (thesis §5.1.1, figure 5.1.1).  The hands do exactly
  what they do in WEIGHT (both flat hands, palms up, alternately up and down), but the head
  tilts to the side, the shoulders rise and the eyebrows go up: the non-manual part alone
  tells MAYBE from WEIGHT.
  Written by the Gebaar authors.
-->
<signstep>
  <head><start action="maybe" library="sasl"/><set_tempo value="0.8"/></head>
  <library name="sasl">
    <action name="maybe">
      <seq>
        <!-- Forearms forward, palms up; head tilts, shoulders rise, eyebrows go up. -->
        <par>
          <turn part="skullbase"><rotation axis="z" angle="0.3"/><speed value="intermedia"/></turn>
          <turn part="l_sternoclavicular"><rotation axis="z" angle="0.2"/><speed value="intermedia"/></turn>
          <turn part="r_sternoclavicular"><rotation axis="z" angle="-0.2"/><speed value="intermedia"/></turn>
          <!-- The shoulders rise; the arms keep their direction (the shoulder joints turn back). -->
          <turn part="l_shoulder"><rotation axis="z" angle="-0.2"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="z" angle="0.2"/><speed value="intermedia"/></turn>
          <trans part="l_eyebrow_joint"><dir axis="y" distance="0.006"/><speed value="intermedia"/></trans>
          <trans part="r_eyebrow_joint"><dir axis="y" distance="0.006"/><speed value="intermedia"/></trans>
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
