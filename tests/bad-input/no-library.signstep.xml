<signstep>
  <head/>
</signstep>
