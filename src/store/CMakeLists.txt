# Module store: owned by its issue; defines somkb_store via somkb_add_library().
