<signstep>
  <library name="empty"/>
</signstep>
