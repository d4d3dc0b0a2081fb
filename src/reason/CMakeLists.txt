# Module reason: owned by its issue; defines somkb_reason via somkb_add_library().
