# Module server: owned by its issue; defines somkb_server via somkb_add_library().
