# placeholder, filled in by the plant_server work
