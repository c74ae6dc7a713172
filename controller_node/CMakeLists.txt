# placeholder, filled in by the controller_node work
