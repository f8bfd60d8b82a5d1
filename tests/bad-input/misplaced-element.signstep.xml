<signstep>
  <library name="t">
    <action name="a">
      <seq>
        <library/>
      <turn part="l_elbow"><rotation axis="1 0 0" angle="0.5"/><speed value="fast"/></turn>
      </seq>
    </action>
  </library>
</signstep>
