% What stands on the (rotated) kitchen table now?
findall(N, (holds(on_Physical(X, knowrob:'Table1')), rdf_global_id(knowrob:N, X)), L), sort(L, OnTable).
