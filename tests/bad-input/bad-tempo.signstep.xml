<signstep>
  <head><set_tempo value="0"/></head>
  <library>
    <action>
      <turn part="l_elbow"><rotation axis="1 0 0" angle="0.5"/><speed value="fast"/></turn>
    </action>
  </library>
</signstep>
