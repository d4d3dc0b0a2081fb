% The fridge door's width, depth and height in metres (unit-typed literals read in SI).
map_object_dimensions(knowrob:'FridgeDoor1', W, D, _H0), H is round(_H0 * 1000) / 1000.
