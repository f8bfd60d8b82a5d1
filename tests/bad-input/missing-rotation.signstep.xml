<signstep>
  <library name="t">
    <action name="a">
      <turn part="l_elbow"><speed value="fast"/></turn>
    </action>
  </library>
</signstep>
