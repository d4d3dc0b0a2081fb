% Where was Cup67 at t0 and where is it now: on the counter, then inside the cupboard.
(holds(on_Physical(knowrob:'Cup67', knowrob:'CounterTop1'), 1700000000) -> Then = on_counter ; Then = elsewhere), (holds(in_ContGeneric(knowrob:'Cup67', knowrob:'Cupboard1')) -> Now = in_cupboard1 ; Now = elsewhere).
