% How wide is the fridge door, in feet?
rdf_has(knowrob:'FridgeDoor1', knowrob:widthOfObject, W), convert_to_unit(W, 'http://qudt.org/vocab/unit#Foot', _Feet0), Feet is round(_Feet0 * 10000) / 10000.
