<signstep>
  <library name="t">
    <action name="a">
      <turn part="l_elbow"><rotation axis="x" angle="NaN"/><speed value="fast"/></turn>
    </action>
  </library>
</signstep>
