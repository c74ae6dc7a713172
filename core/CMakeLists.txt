# placeholder, filled in by the core work
