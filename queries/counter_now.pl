% What is on the counter top now?
findall(N, (holds(on_Physical(X, knowrob:'CounterTop1')), rdf_global_id(knowrob:N, X)), L), sort(L, OnCounter).
