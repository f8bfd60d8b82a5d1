<signstep>
  <library name="t">
    <action name="a">
      <trans part="r_wrist"><dir axis="y" distance="1000"/><speed value="fast"/></trans>
    </action>
  </library>
</signstep>
