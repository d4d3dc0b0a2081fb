% Which handles belong to the dishwasher (parts of parts included)?
findall(_N, (owl_has(knowrob:'Dishwasher1', knowrob:properPhysicalParts, H), rdfs_individual_of(H, knowrob:'Handle'), rdf_global_id(knowrob:_N, H)), _L), sort(_L, Handles).
