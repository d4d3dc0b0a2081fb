# Module engine: owned by its issue; defines somkb_engine via somkb_add_library().
