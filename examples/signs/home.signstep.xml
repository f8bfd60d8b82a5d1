<?xml version="1.0" encoding="UTF-8"?>
<!--
  HOME, South African Sign Language (SASL), after the thesis's example (Fourie 2006, §5.1.2,
  figure 5.1.3).  Both flat hands come together in front of the chest, fingers straight and
  tips touching like a roof, then part a little and touch again.
  Motion: both shoulders flex and adduct and the elbows bend so the forearms slope up toward
  the midline; the wrists turn the palms to face each other; the hands tap twice.
  Written by the Gebaar authors.
-->
<signstep>
  <head>
    <start action="home" library="sasl"/>
    <set_tempo value="0.8"/>
  </head>
  <library name="sasl">
    <action name="home">
      <seq>
        <!-- Upper arms turn inward about their length, come forward and out a little; the
             elbows bend so the forearms slope in toward the midline and the fingertips meet. -->
        <par>
          <turn part="l_shoulder"><rotation axis="y" angle="-0.53"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="y" angle="0.53"/><speed value="intermedia"/></turn>
          <turn part="l_shoulder"><rotation axis="x" angle="-0.65"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="x" angle="-0.65"/><speed value="intermedia"/></turn>
          <turn part="l_shoulder"><rotation axis="z" angle="0.3"/><speed value="intermedia"/></turn>
          <turn part="r_shoulder"><rotation axis="z" angle="-0.3"/><speed value="intermedia"/></turn>
          <turn part="l_elbow"><rotation axis="x" angle="-1.5"/><speed value="intermedia"/></turn>
          <turn part="r_elbow"><rotation axis="x" angle="-1.5"/><speed value="intermedia"/></turn>
          <turn part="l_wrist"><rotation axis="y" angle="-0.3"/><speed value="intermedia"/></turn>
          <turn part="r_wrist"><rotation axis="y" angle="0.3"/><speed value="intermedia"/></turn>
        </par>
        <par>
          <turn part="l_shoulder"><rotation axis="0 1 0" angle="0.12"/><speed value="fast"/></turn>
          <turn part="r_shoulder"><rotation axis="0 1 0" angle="-0.12"/><speed value="fast"/></turn>
        </par>
        <par>
          <turn part="l_shoulder"><rotation axis="0 1 0" angle="-0.12"/><speed value="fast"/></turn>
          <turn part="r_shoulder"><rotation axis="0 1 0" angle="0.12"/><speed value="fast"/></turn>
        </par>
        <hold><time value="0.3" unit="second"/></hold>
        <par>
          <turn part="l_shoulder" mode="absolute"><rotation axis="1 0 0" angle="0"/><speed value="slow"/></turn>
          <turn part="r_shoulder" mode="absolute"><rotation axis="1 0 0" angle="0"/><speed value="slow"/></turn>
          <turn part="l_elbow" mode="absolute"><rotation axis="1 0 0" angle="0"/><speed value="slow"/></turn>
          <turn part="r_elbow" mode="absolute"><rotation axis="1 0 0" angle="0"/><speed value="slow"/></turn>
          <turn part="l_wrist" mode="absolute"><rotation axis="1 0 0" angle="0"/><speed value="slow"/></turn>
          <turn part="r_wrist" mode="absolute"><rotation axis="1 0 0" angle="0"/><speed value="slow"/></turn>
        </par>
      </seq>
    </action>
  </library>
</signstep>
