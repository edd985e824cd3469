<?xml version="1.0"?>
<scene>
  <body id="1" name="table" kind="location">
    <color>1.0000 0.6000 0.6000 0.6000</color>
  </body>
  <body id="10" name="cup_red" kind="goal">
    <color>1.0000 0.6000 0.6000 0.6000</color>
  </body>
  <body id="15" name="goggles" kind="tracker">
    <color>1.0000 0.6000 0.6000 0.6000</color>
  </body>
</scene>
