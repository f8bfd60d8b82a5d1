<!-- A tempo that is finite but far out of range: said to be out of range, not "not finite". -->
<signstep>
  <head><set_tempo value="1e300"/></head>
  <library>
    <action>
      <turn part="l_elbow"><rotation axis="1 0 0" angle="0.5"/><speed value="fast"/></turn>
    </action>
  </library>
</signstep>
