% social.lp -- social constraints on action kinds (paper Sec. 2.2.3, DESIGN.md Table 1).
%
% Inputs : goal/1 (goals.lp), states (states.lp: person/1, handExtended/2, graspedBy/2, ...),
%          ontology facts (affordance/3, handover_role/2, suits/2, used_for/2, isa/2),
%          context facts a user may state: social_off (no social behaviour: the paper's
%          baselines), respectful(P) (P is owed respect: an elder, a guest), formal_serving,
%          extendedHand(P, Side); plan/3 (plan(Step, Action, Object): the planned compound
%          actions and the objects they take, given when binding constraints to a plan); what
%          failed earlier in the command (failed/4, motion_failure/3).
% Outputs: constraint/3 (constraint(Action, Key, Value)), suitable/2 (suitable(Drink, Cup)),
%          goal/1 (formal serving adds belowOf(Tray, O)), concerns/4 (which object a constraint
%          is about), bound/4 (bound(Step, Action, Key, Value) for a given plan).
%
% The constraints follow from what the knowledge base knows about the objects (a handle, a
% hot drink, a tray for formal serving) and from the situation (who the person is, whether
% they hold out a hand) -- never from a case number.

#defined social_off/0. #defined respectful/1. #defined formal_serving/0. #defined plan/3.
#defined failed/4. #defined motion_failure/3.
#defined isa/2. #defined handover_role/2. #defined used_for/2. #defined suits/2. #defined affordance/3.

social :- not social_off.

% The robot hands O over to person P when the goal is that P holds O.
handover(P, O) :- goal(graspedBy(P, O)), person(P).

% Formal serving: the thing handed over rides on a tray the knowledge base says is for formal
% serving (the nearest such tray, then the first by name); the goal gains belowOf(Tray, O)
% and the tray, not the thing, is transferred.
serving_tray(T) :- isa(T, K), used_for(K, formal_serving), scene_thing(T).
tray_dist(T, D) :- serving_tray(T), rpose(T, X, Y, _, _), D = X*X + Y*Y.
tray_dist(T, (X-BX)**2 + (Y-BY)**2) :- serving_tray(T), not rpose(T, _, _, _, _), posX(T, X), posY(T, Y), robot_at(BX, BY).
tray_dist(T, 999999999) :- serving_tray(T), not tray_located(T).
tray_located(T) :- tray_dist(T, D), D < 999999999.
tray_beaten(T) :- tray_dist(T, D), tray_dist(U, E), U != T, (E, U) < (D, T).
on_tray(O, T) :- social, formal_serving, handover(_, O), serving_tray(T), not tray_beaten(T), O != T.
goal(belowOf(T, O)) :- on_tray(O, T).
constraint(transfer_object, target_object, T) :- on_tray(O, T).
concerns(transfer_object, target_object, T, (O; T)) :- on_tray(O, T).

% Affordance-aware handover (the paper's knife example; DESIGN.md case 2): an object with a part
% that is offered toward the person (a handle, handover_role(grasp, offer)) and a part the robot
% holds (handover_role(wrap, hold)) is held by the latter and transferred with the former
% toward the person.  This is the default presentation; a more specific manner replaces it:
% respect (both hands hold the object's body, so no hand is free to keep the handle turned to
% the person), an extended hand (the object is placed into the hand as it comes), or a tray
% (the tray is what is handed over).  So each situation of Table 1 gets one manner.
offer_part(O, K) :- handover(_, O), affordance(O, K, _), handover_role(K, offer).
hold_part(O, K) :- handover(_, O), affordance(O, K, _), handover_role(K, hold).
specific_manner(P) :- handover(P, _), respectful(P).
specific_manner(P) :- handover(P, _), handExtended(P, _).
specific_manner(P) :- handover(P, O), on_tray(O, _).
affordance_handover(P, O) :- social, handover(P, O), offer_part(O, _), hold_part(O, _), not specific_manner(P).
constraint(hold_object, affordance, K) :- affordance_handover(_, O), hold_part(O, K).
constraint(transfer_object, affordance, K) :- affordance_handover(_, O), offer_part(O, K).
concerns(hold_object, affordance, K, O) :- affordance_handover(_, O), hold_part(O, K).
concerns(transfer_object, affordance, K, O) :- affordance_handover(_, O), offer_part(O, K).

% Respect: a person owed respect (an elder, a guest) receives with both of the robot's hands.
constraint(transfer_object, robot_group, dual_arm) :- social, handover(P, _), respectful(P).

% Intention: a person who holds out a hand receives into that hand -- unless this command found the
% hand out of the robot's reach: no stance from which to hand over there (across a table, say); then the
% object is held out where the person can reach, as for a person who holds no hand out (they reach
% further).  (failed/4 and motion_failure/3: the executive's record, rules/README.md)
hand_out_of_reach(P) :- handExtended(P, _), failed(N, motion, approach_base(P), _), motion_failure(N, no_stance, _).
constraint(transfer_object, goal_position, person_hand) :- social, handover(P, _), handExtended(P, _),
                                                          not hand_out_of_reach(P).

% Hot into a mug, cold into a glass: the cups here in which the knowledge base serves the drink
% (suits/2 from stamp:servedIn); the nearest is the pour target.
suitable(D, K) :- goal(inContGeneric(_, D)), isa(D, DC), suits(DC, CC), isa(K, CC), isa(K, cup), scene_thing(K).
cup_dist(K, D) :- suitable(_, K), rpose(K, X, Y, _, _), D = X*X + Y*Y.
cup_dist(K, (X-BX)**2 + (Y-BY)**2) :- suitable(_, K), not rpose(K, _, _, _, _), posX(K, X), posY(K, Y), robot_at(BX, BY).
cup_beaten(Dr, K) :- suitable(Dr, K), suitable(Dr, L), L != K, cup_dist(K, D), cup_dist(L, E), (E, L) < (D, K).
pour_target(Dr, K) :- suitable(Dr, K), not cup_beaten(Dr, K).
constraint(pour_object, target_object, K) :- social, pour_target(_, K).
concerns(pour_object, target_object, K, Dr) :- social, pour_target(Dr, K).

% Binding to a plan (GetConstraints): a constraint applies to every planned step of its action
% kind that takes an object it concerns.
bound(I, A, K, V) :- plan(I, A, O), constraint(A, K, V), concerns(A, K, V, O).
bound(I, A, K, V) :- plan(I, A, _), constraint(A, K, V), not concerned(A, K, V).
concerned(A, K, V) :- concerns(A, K, V, _).

#show constraint/3. #show suitable/2. #show goal/1. #show bound/4.
