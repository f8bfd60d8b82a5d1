<sigml>
  <hns_sign/>
</sigml>
