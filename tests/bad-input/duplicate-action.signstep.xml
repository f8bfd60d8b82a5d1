<signstep>
  <library>
    <action name="a">
      <turn part="l_elbow"><rotation axis="1 0 0" angle="0.5"/><speed value="fast"/></turn>
    </action>
    <action name="a">
      <turn part="l_elbow"><rotation axis="1 0 0" angle="0.5"/><speed value="fast"/></turn>
    </action>
  </library>
</signstep>
