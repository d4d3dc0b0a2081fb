% What stands on the (rotated) kitchen table now?
findall(_N, (holds(on_Physical(X, knowrob:'Table1')), rdf_global_id(knowrob:_N, X)), _L), sort(_L, OnTable).
