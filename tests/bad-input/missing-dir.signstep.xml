<signstep>
  <library name="t">
    <action name="a">
      <trans part="r_wrist"><speed value="fast"/></trans>
    </action>
  </library>
</signstep>
