<signstep>
  <library name="t">
    <action name="a">
      <turn part="l_elbow"><rotation axis="1 0 0" angle="0.5"/><time value="-2" unit="second"/></turn>
    </action>
  </library>
</signstep>
