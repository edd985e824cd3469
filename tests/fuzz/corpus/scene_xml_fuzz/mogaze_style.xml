<scene>
<body id="15" name="goggles"><meshfile src="meshes/goggles.stl"/><color>1 0.1 0.1 0.1</color></body>
<body id="1" name="table"><meshfile src="meshes/table.stl"/><color>1 0.7 0.5 0.3</color></body>
<body id="10" name="cup_red"><color>1 1 0 0</color></body>
</scene>
