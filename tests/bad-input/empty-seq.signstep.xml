<signstep>
  <library name="t">
    <action name="a">
      <seq></seq>
    </action>
  </library>
</signstep>
