# placeholder, filled in by the supervisor work
