<!-- A time past f32's range is finite: too long, not "not a finite number". -->
<signstep>
  <library name="t">
    <action name="a">
      <hold><time value="4e38" unit="minute"/></hold>
    </action>
  </library>
</signstep>
