% Which handles belong to the dishwasher (parts of parts included)?
findall(N, (owl_has(knowrob:'Dishwasher1', knowrob:properPhysicalParts, H), rdfs_individual_of(H, knowrob:'Handle'), rdf_global_id(knowrob:N, H)), L), sort(L, Handles).
