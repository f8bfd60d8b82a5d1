<signstep>
  <library name="t">
    <action name="a">
      <turn part="l_elbow"><rotation axis="0 0 0" angle="0.5"/><speed value="fast"/></turn>
    </action>
  </library>
</signstep>
