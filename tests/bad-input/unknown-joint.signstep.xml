<signstep>
  <library name="t">
    <action name="a">
      <turn part="l_elbw"><rotation axis="1 0 0" angle="0.5"/><speed value="fast"/></turn>
    </action>
  </library>
</signstep>
