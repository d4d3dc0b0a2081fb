% What is on the counter top now?
findall(_N, (holds(on_Physical(X, knowrob:'CounterTop1')), rdf_global_id(knowrob:_N, X)), _L), sort(_L, OnCounter).
