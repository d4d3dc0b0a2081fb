% What is inside Drawer3 now (its own parts left out)?
findall(_N, (holds(in_ContGeneric(X, knowrob:'Drawer3')), \+ owl_has(knowrob:'Drawer3', knowrob:properPhysicalParts, X), rdf_global_id(knowrob:_N, X)), _L), sort(_L, Inside).
