<signstep>
  <library name="t">
    <action name="a">
    </action>
  </library>
</signstep>
