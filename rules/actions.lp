% actions.lp -- the action library of stamp (the paper's Table A1: all twenty actions).
%
% Inputs  (#defined below): init/1 (current states), isa/2 (ontology classes), suitable/2
%          (social knowledge: drink D suits cup C), maybe/1 (fluents that may become true;
%          planning.lp computes it), expand/1 (action instances being decomposed; decompose.lp).
% Outputs: schema/2 (Name, compound|primitive), param/3 (Name, Index, Type), plannable/1,
%          behavior/2 (primitive Name, behavior module), fluent/2 (Name, Arity),
%          action/2 (Instance, Name), pre/2, npre/2 (negative precondition), add/2, del/2,
%          decompose/3 (Instance, Order, SubInstance), derived/2, derived/3, inherits/2, shares/3, uses/2,
%          observable/1 (fluent names perception can tell), about/2, anchor/1 (object relevance),
%          hard/1, unsettled/1, drove/2 (what the failure feedback failed/4 means: "failure feedback").
%
% How to read an action (PDDL style, one block per action):
%   action(hold_object(H,O,P), hold_object) :- <typed parameters>.     the instances
%   pre(A, F)  / npre(A, F)   :- action(A, hold_object), ...           preconditions (+ / -)
%   add(A, F)  / del(A, F)    :- ...                                   effects
%   decompose(A, I, B)        :- expand(A), ...                        I-th sub-action, arguments passed down
% A variable of an effect that is no parameter ranges over its type (del of every other place).
% Add or change an action here only: the planner, the decomposer, the PDDL export and
% `stamp rules check` read everything from these atoms.
%
% The model in brief.  Where the robot is: baseAt(P) for places P (furniture, people); it starts
% at every place whose things are inWorkspace, and places reachable together from there stay so.
% Actions that need the base somewhere name that place as a parameter (hold_object(H,O,P):
% O stands on P).  The planner chooses the plannable actions (compound ones, and open_hand,
% move_base, pour_object, putin_object, relocate_obstacle); the other primitives appear only by
% decomposition, skipped when their effects already hold (decompose.lp).  A tray carries what
% stands on it: a person holding the tray holds the milk on it (derived/3 below), so the goal
% graspedBy(obj_human,obj_milk) + belowOf(obj_tray,obj_milk) is met by stacking the milk on the
% tray and delivering the tray.  A drink is poured into the cup that suits it (suitable/2).

#defined init/1.  #defined goal/1.  #defined isa/2.  #defined suitable/2.  #defined maybe/1.  #defined expand/1.
#defined failed/4.  #defined failed_when/2.  #defined done/3.  #defined seen_when/2.  #defined revised/1.
#defined motion_failure/3.  #defined blocked_by/2.  #defined failed_stance/3.  #defined failed_hand/2.

% ---------------------------------------------------------------- types (from the ontology) --
hand(H)   :- isa(H, robot_hand).
person(P) :- isa(P, person).
cup(C)    :- isa(C, cup).
tray(T)   :- isa(T, tray).
thing(X)  :- isa(X, object).
% places the robot base drives to: furniture and people
place(P)  :- isa(P, furniture).
place(P)  :- person(P).
% what can be poured: a drink or the package that holds one
pourable(D) :- isa(D, drink).
pourable(D) :- isa(D, packaging).
% a container with a door (its door state matters): perception tells its door's angle
hasDoor(C) :- init(opened(C)).
hasDoor(C) :- init(closed(C)).
hasDoor(C) :- init(ajar(C)).
% places reachable together from where the robot stands now stay reachable together
% (the person standing at the table: driving to the table does not leave the person)
% where things stand now; what stands somewhere (and is no furniture) can be taken
at(X, P) :- init(on(X, P)).
at(X, P) :- init(in(X, P)).
graspable(O) :- at(O, _), not place(O).
graspable(O) :- init(graspedBy(H, O)), hand(H).
start(P) :- init(baseAt(P)).
start(P) :- init(inWorkspace(P, _)), place(P).
start(P) :- init(inWorkspace(O, _)), at(O, P), place(P).
start(P) :- parked(P).
% ... unless an action there found no motion from where the base stands (failure feedback below),
% or P's door is not open: the base stands before a closed door at its handle and before an open
% one at the opening, so a door that changed (swung shut, ajar) needs the base to approach again
stand(P) :- start(P), not unsettled(P), not door_not_open(P).
door_not_open(P) :- hasDoor(P), not init(opened(P)).
together(P, Q) :- stand(P), stand(Q), P != Q.
% the initial state the planner starts from: the inferred states plus where the base stands
initially(F) :- init(F).
initially(inWay(X,O)) :- in_way(X,O).
initially(baseAt(P)) :- stand(P).
% generic individuals of a goal: obj_cup = "some cup" (a goal may name the class, not the object)
generic(obj_cup, cup).
% which hand to prefer when both would do (planning.lp turns prefers/2 into a #heuristic): the hand on
% the side of the robot the object stands (states.lp sideOf/2), else the right hand
preferred(right_hand).
takes(A, O) :- action(A, hold_object), A = hold_object(H,O,P).
takes(A, O) :- action(A, takeout_object), A = takeout_object(H,O,C).
takes(A, X) :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P).
% -- unless that hand found no stance from which to take O (the failure feedback below: no base pose on
% the floor map lets it reach O): then the other hand is preferred for O in this command
prefers(A, H) :- takes(A, O), uses(A, H), init(sideOf(O, H)), not stanceless(O, H).
prefers(A, H) :- uses(A, H), preferred(H), not sided(A).
prefers(A, H) :- takes(A, O), uses(A, H), hand(H), stanceless(O, H2), H != H2, not stanceless(O, H).
sided(A) :- takes(A, O), init(sideOf(O, _)).
sided(A) :- takes(A, O), stanceless(O, _).

% ---------------------------------------------------------------- fluents -------------------
fluent(openedHand, 1).   fluent(emptyHand, 1).    fluent(graspedBy, 2).   fluent(on, 2).
fluent(in, 2).           fluent(obstruct, 2).     fluent(opened, 1).      fluent(baseAt, 1).
fluent(belowOf, 2).      fluent(inContGeneric, 2). fluent(armAt, 2).       fluent(inWay, 2).

% what each fluent is about (planning.lp's object relevance follows these links)
about(openedHand(H), H)       :- fl(openedHand(H)).
about(emptyHand(H), H)        :- fl(emptyHand(H)).
about(graspedBy(X,O), X)      :- fl(graspedBy(X,O)).
about(graspedBy(X,O), O)      :- fl(graspedBy(X,O)).
about(on(O,S), O)             :- fl(on(O,S)).
about(on(O,S), S)             :- fl(on(O,S)).
about(in(O,C), O)             :- fl(in(O,C)).
about(in(O,C), C)             :- fl(in(O,C)).
about(obstruct(X,O), X)       :- fl(obstruct(X,O)).
about(obstruct(X,O), O)       :- fl(obstruct(X,O)).
about(opened(C), C)           :- fl(opened(C)).
about(baseAt(P), P)           :- fl(baseAt(P)).
about(belowOf(T,O), T)        :- fl(belowOf(T,O)).
about(belowOf(T,O), O)        :- fl(belowOf(T,O)).
about(inContGeneric(C,D), C)  :- fl(inContGeneric(C,D)).
about(inContGeneric(C,D), D)  :- fl(inContGeneric(C,D)).
about(inWay(X,O), X)          :- fl(inWay(X,O)).
about(inWay(X,O), O)          :- fl(inWay(X,O)).
about(armAt(H,O), H)          :- fl(armAt(H,O)).
about(armAt(H,O), O)          :- fl(armAt(H,O)).
fl(F) :- initially(F).  fl(F) :- goal(F).  fl(F) :- pre(_, F).  fl(F) :- npre(_, F).
fl(F) :- add(_, F).     fl(F) :- del(_, F).  fl(F) :- derived(F, _).  fl(F) :- derived(_, F).
fl(F) :- derived(F, _, _).  fl(G) :- derived(_, G, _).  fl(G) :- derived(_, _, G).
% things every plan may involve, whatever the goal: the hands, the places, the people
anchor(X) :- hand(X).  anchor(X) :- place(X).

% the fluents perception can tell (the executive checks a primitive's preconditions and effects
% on these only; baseAt and armAt are the planner's own bookkeeping)
observable(openedHand). observable(emptyHand). observable(graspedBy). observable(on). observable(in).
observable(obstruct).   observable(opened).    observable(belowOf).   observable(inContGeneric).

% ---------------------------------------------------------------- behavior modules ---------
behavior(approach_arm, "ApproachToObject").   behavior(move_arm, "MoveArm").
behavior(approach_base, "MoveBase").          behavior(move_base, "MoveBase").
behavior(open_hand, "OpenCloseHand").         behavior(close_hand, "OpenCloseHand").
behavior(open_door, "OpenDoor").              behavior(close_door, "OpenDoor").
behavior(transfer_object, "TransferObject").  behavior(pour_object, "PourObject").
behavior(putin_object, "PutObject").          behavior(putup_object, "PlaceObject").
behavior(relocate_obstacle, "RelocateObstacle").

% ---------------------------------------------------------------- derived states -----------
% "some cup contains D": a cup that suits D (social.lp's suitable/2), any cup if none is known
derived(inContGeneric(G, D), inContGeneric(C, D)) :- generic(G, K), isa(C, K), maybe(inContGeneric(C, D)), suitable(D, C).
derived(inContGeneric(G, D), inContGeneric(C, D)) :- generic(G, K), isa(C, K), maybe(inContGeneric(C, D)), not suitable(D, _).
% "a person holds some cup"
derived(graspedBy(P, G), graspedBy(P, O)) :- generic(G, K), isa(O, K), person(P), maybe(graspedBy(P, O)), not isa(G, K).
% a person who holds a tray holds what stands on it (formal serving: the milk comes on the tray)
derived(graspedBy(P, O), graspedBy(P, T), belowOf(T, O)) :- person(P), tray(T), maybe(belowOf(T, O)).

% ================================================================ primitive actions =========
% 1 approach_arm(H, O, P): move hand H to the pre-grasp pose of O (at place P)
schema(approach_arm, primitive). param(approach_arm, 1, hand). param(approach_arm, 2, object). param(approach_arm, 3, place).
action(approach_arm(H,O,P), approach_arm) :- expand(approach_arm(H,O,P)).
pre(A, openedHand(H)) :- action(A, approach_arm), A = approach_arm(H,O,P).
pre(A, baseAt(P))     :- action(A, approach_arm), A = approach_arm(H,O,P).
pre(A, emptyHand(H))  :- action(A, approach_arm), A = approach_arm(H,O,P).
% into a container: its door open, nothing in front of O (perception tells both before the motion)
pre(A, opened(P))     :- action(A, approach_arm), A = approach_arm(H,O,P), hasDoor(P), O != P.
npre(A, obstruct(X,O)) :- action(A, approach_arm), A = approach_arm(H,O,P), graspable(X), X != O.
add(A, armAt(H,O))    :- action(A, approach_arm), A = approach_arm(H,O,P).

% 2 approach_base(P): drive the base to approach place P
schema(approach_base, primitive). param(approach_base, 1, place).
action(approach_base(P), approach_base) :- expand(approach_base(P)).
add(A, baseAt(P)) :- action(A, approach_base), A = approach_base(P).
del(A, baseAt(Q)) :- action(A, approach_base), A = approach_base(P), place(Q), Q != P, not together(P, Q).

% 4 close_door(H, C): swing the door of C shut with the hand on its handle
schema(close_door, primitive). param(close_door, 1, hand). param(close_door, 2, container).
action(close_door(H,C), close_door) :- expand(close_door(H,C)).
del(A, opened(C)) :- action(A, close_door), A = close_door(H,C).

% 5 close_hand(H): close the gripper
schema(close_hand, primitive). param(close_hand, 1, hand).
action(close_hand(H), close_hand) :- expand(close_hand(H)).
del(A, openedHand(H)) :- action(A, close_hand), A = close_hand(H).

% 9 move_arm(H, O): move the end-effector of H from where it is to O
schema(move_arm, primitive). param(move_arm, 1, hand). param(move_arm, 2, object).
action(move_arm(H,O), move_arm) :- expand(move_arm(H,O)).
add(A, armAt(H,O)) :- action(A, move_arm), A = move_arm(H,O).

% 10 move_base(P): drive the base from where it is to place P (the planner's way to go somewhere)
schema(move_base, primitive). param(move_base, 1, place). plannable(move_base).
action(move_base(P), move_base) :- place(P).
action(move_base(P), move_base) :- expand(move_base(P)).
add(A, baseAt(P)) :- action(A, move_base), A = move_base(P).
del(A, baseAt(Q)) :- action(A, move_base), A = move_base(P), place(Q), Q != P, not together(P, Q).
% the base does not drive off with a hand on something fixed (a door's handle)
npre(A, graspedBy(H,C)) :- action(A, move_base), hand(H), place(C).

% 12 open_door(H, C): swing the door of C open with the hand on its handle
schema(open_door, primitive). param(open_door, 1, hand). param(open_door, 2, container).
action(open_door(H,C), open_door) :- expand(open_door(H,C)).
add(A, opened(C)) :- action(A, open_door), A = open_door(H,C).
% the base stood where the hand reaches the door's handle, which is not where an arm reaches into
% the open container (the door swung into that place): it no longer stands "at C" afterwards,
% so open_container's closing approach_base re-positions the base instead of being skipped
del(A, baseAt(C)) :- action(A, open_door), A = open_door(H,C).

% 13 open_hand(H): open the gripper (planned before a grasp when the hand is closed); it lets go of
% a fixed thing it holds (a door's handle), never of a thing that would fall
schema(open_hand, primitive). param(open_hand, 1, hand). plannable(open_hand).
action(open_hand(H), open_hand) :- hand(H).
action(open_hand(H), open_hand) :- expand(open_hand(H)).
npre(A, graspedBy(H,X)) :- action(A, open_hand), A = open_hand(H), graspable(X).
add(A, openedHand(H))  :- action(A, open_hand), A = open_hand(H).
add(A, emptyHand(H))   :- action(A, open_hand), A = open_hand(H).
del(A, graspedBy(H,C)) :- action(A, open_hand), A = open_hand(H), place(C).

% 14 pour_object(H, D, C, P): pour drink D, held in H, into cup C standing on P
schema(pour_object, primitive). param(pour_object, 1, hand). param(pour_object, 2, object).
param(pour_object, 3, cup). param(pour_object, 4, place). plannable(pour_object).
% (only drinks a goal asks for are poured: pouring anything else never helps, and drinks x cups
%  instances would dominate grounding in a big kitchen)
wanted(D) :- goal(inContGeneric(_, D)).
action(pour_object(H,D,C,P), pour_object) :- hand(H), pourable(D), wanted(D), cup(C), at(C,P), place(P), C != D.
action(pour_object(H,D,C,P), pour_object) :- expand(pour_object(H,D,C,P)).
pre(A, graspedBy(H,D))      :- action(A, pour_object), A = pour_object(H,D,C,P).
pre(A, on(C,P))             :- action(A, pour_object), A = pour_object(H,D,C,P).
pre(A, baseAt(P))           :- action(A, pour_object), A = pour_object(H,D,C,P).
add(A, inContGeneric(C,D))  :- action(A, pour_object), A = pour_object(H,D,C,P).

% 15 putin_object(H, O, C): put O, held in H, into container C (the robot stands at C)
schema(putin_object, primitive). param(putin_object, 1, hand). param(putin_object, 2, object).
param(putin_object, 3, container). plannable(putin_object).
action(putin_object(H,O,C), putin_object) :- hand(H), graspable(O), hasDoor(C).
action(putin_object(H,O,C), putin_object) :- expand(putin_object(H,O,C)).
pre(A, graspedBy(H,O)) :- action(A, putin_object), A = putin_object(H,O,C).
pre(A, baseAt(C))      :- action(A, putin_object), A = putin_object(H,O,C).
pre(A, opened(C))      :- action(A, putin_object), A = putin_object(H,O,C), hasDoor(C).
add(A, in(O,C))        :- action(A, putin_object), A = putin_object(H,O,C).
add(A, emptyHand(H))   :- action(A, putin_object), A = putin_object(H,O,C).
add(A, openedHand(H))  :- action(A, putin_object), A = putin_object(H,O,C).
del(A, graspedBy(H,O)) :- action(A, putin_object), A = putin_object(H,O,C).

% 16 putup_object(H, O, T, P): put O, held in H, on top of T (which stands on P)
schema(putup_object, primitive). param(putup_object, 1, hand). param(putup_object, 2, object).
param(putup_object, 3, object). param(putup_object, 4, place).
action(putup_object(H,O,T,P), putup_object) :- expand(putup_object(H,O,T,P)).
pre(A, graspedBy(H,O)) :- action(A, putup_object), A = putup_object(H,O,T,P).
pre(A, baseAt(P))      :- action(A, putup_object), A = putup_object(H,O,T,P).
add(A, on(O,T))        :- action(A, putup_object), A = putup_object(H,O,T,P).
add(A, belowOf(T,O))   :- action(A, putup_object), A = putup_object(H,O,T,P).
del(A, graspedBy(H,O)) :- action(A, putup_object), A = putup_object(H,O,T,P).
add(A, emptyHand(H))   :- action(A, putup_object), A = putup_object(H,O,T,P).

% 17 relocate_obstacle(H, X, O, P): move X, which blocks the way to O at P, aside (hand empty after)
schema(relocate_obstacle, primitive). param(relocate_obstacle, 1, hand). param(relocate_obstacle, 2, object).
param(relocate_obstacle, 3, object). param(relocate_obstacle, 4, place). plannable(relocate_obstacle).
% X blocks O: perceived (obstruct/2), or found in the way by a motion about O (in_way/2, failure feedback)
blocks(X, O) :- init(obstruct(X, O)).
blocks(X, O) :- in_way(X, O).
action(relocate_obstacle(H,X,O,P), relocate_obstacle) :- hand(H), blocks(X,O), at(X,P).
action(relocate_obstacle(H,X,O,P), relocate_obstacle) :- expand(relocate_obstacle(H,X,O,P)).
pre(A, emptyHand(H))    :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P).
pre(A, openedHand(H))   :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P).
pre(A, obstruct(X,O))   :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P), init(obstruct(X,O)).
pre(A, inWay(X,O))      :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P), in_way(X,O).
del(A, inWay(X,O))      :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P).
pre(A, baseAt(P))       :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P).
pre(A, opened(P))       :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P), hasDoor(P).
npre(A, obstruct(Y,X))  :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P), init(obstruct(Y,X)).
npre(A, graspedBy(G,X)) :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P), hand(G).
del(A, obstruct(X,O))   :- action(A, relocate_obstacle), A = relocate_obstacle(H,X,O,P).

% 20 transfer_object(H, O, P): hand O over from H to person P (the robot stands at P)
schema(transfer_object, primitive). param(transfer_object, 1, hand). param(transfer_object, 2, object).
param(transfer_object, 3, person).
action(transfer_object(H,O,P), transfer_object) :- expand(transfer_object(H,O,P)).
pre(A, graspedBy(H,O)) :- action(A, transfer_object), A = transfer_object(H,O,P).
pre(A, baseAt(P))      :- action(A, transfer_object), A = transfer_object(H,O,P).
add(A, graspedBy(P,O)) :- action(A, transfer_object), A = transfer_object(H,O,P).
del(A, graspedBy(H,O)) :- action(A, transfer_object), A = transfer_object(H,O,P).

% ================================================================ compound actions ==========
% 7 grasp_object(H, O): close the hand on O (the arm is at O) -- close_hand
schema(grasp_object, compound). param(grasp_object, 1, hand). param(grasp_object, 2, object).
action(grasp_object(H,O), grasp_object) :- expand(grasp_object(H,O)).
add(A, graspedBy(H,O)) :- action(A, grasp_object), A = grasp_object(H,O).
del(A, emptyHand(H))   :- action(A, grasp_object), A = grasp_object(H,O).
del(A, openedHand(H))  :- action(A, grasp_object), A = grasp_object(H,O).
decompose(A, 1, close_hand(H)) :- expand(A), A = grasp_object(H,O).

% 8 hold_object(H, O, P): take O standing on P with one hand -- approach_base approach_arm grasp_object
schema(hold_object, compound). param(hold_object, 1, hand). param(hold_object, 2, object).
param(hold_object, 3, place). plannable(hold_object).
action(hold_object(H,O,P), hold_object) :- hand(H), graspable(O), place(P), at(O,P).
action(hold_object(H,O,P), hold_object) :- expand(hold_object(H,O,P)).
pre(A, emptyHand(H))    :- action(A, hold_object), A = hold_object(H,O,P).
pre(A, openedHand(H))   :- action(A, hold_object), A = hold_object(H,O,P).
pre(A, on(O,P))         :- action(A, hold_object), A = hold_object(H,O,P).
npre(A, obstruct(X,O))  :- action(A, hold_object), A = hold_object(H,O,P), init(obstruct(X,O)).
npre(A, inWay(X,O))     :- action(A, hold_object), A = hold_object(H,O,P), in_way(X,O).
add(A, graspedBy(H,O))  :- action(A, hold_object), A = hold_object(H,O,P).
add(A, baseAt(P))       :- action(A, hold_object), A = hold_object(H,O,P).
del(A, emptyHand(H))    :- action(A, hold_object), A = hold_object(H,O,P).
del(A, openedHand(H))   :- action(A, hold_object), A = hold_object(H,O,P).
del(A, on(O,P))         :- action(A, hold_object), A = hold_object(H,O,P).
% taken up, it stands on nothing any more, and no tray carries it
del(A, on(O,S))         :- action(A, hold_object), A = hold_object(H,O,P), thing(S).
del(A, belowOf(T,O))    :- action(A, hold_object), A = hold_object(H,O,P), tray(T).
del(A, baseAt(Q))       :- action(A, hold_object), A = hold_object(H,O,P), place(Q), Q != P, not together(P, Q).
decompose(A, 1, approach_base(P))      :- expand(A), A = hold_object(H,O,P).
decompose(A, 2, approach_arm(H,O,P))   :- expand(A), A = hold_object(H,O,P).
decompose(A, 3, grasp_object(H,O))     :- expand(A), A = hold_object(H,O,P).

% 19 takeout_object(H, O, C): take O out of container C -- approach_base hold_object
schema(takeout_object, compound). param(takeout_object, 1, hand). param(takeout_object, 2, object).
param(takeout_object, 3, container). plannable(takeout_object).
action(takeout_object(H,O,C), takeout_object) :- hand(H), init(in(O,C)), place(C).
action(takeout_object(H,O,C), takeout_object) :- expand(takeout_object(H,O,C)).
pre(A, emptyHand(H))    :- action(A, takeout_object), A = takeout_object(H,O,C).
pre(A, openedHand(H))   :- action(A, takeout_object), A = takeout_object(H,O,C).
pre(A, in(O,C))         :- action(A, takeout_object), A = takeout_object(H,O,C).
pre(A, opened(C))       :- action(A, takeout_object), A = takeout_object(H,O,C), hasDoor(C).
npre(A, obstruct(X,O))  :- action(A, takeout_object), A = takeout_object(H,O,C), init(obstruct(X,O)).
npre(A, inWay(X,O))     :- action(A, takeout_object), A = takeout_object(H,O,C), in_way(X,O).
add(A, graspedBy(H,O))  :- action(A, takeout_object), A = takeout_object(H,O,C).
add(A, baseAt(C))       :- action(A, takeout_object), A = takeout_object(H,O,C).
del(A, emptyHand(H))    :- action(A, takeout_object), A = takeout_object(H,O,C).
del(A, openedHand(H))   :- action(A, takeout_object), A = takeout_object(H,O,C).
del(A, in(O,C))         :- action(A, takeout_object), A = takeout_object(H,O,C).
del(A, baseAt(Q))       :- action(A, takeout_object), A = takeout_object(H,O,C), place(Q), Q != C, not together(C, Q).
decompose(A, 1, approach_base(C))      :- expand(A), A = takeout_object(H,O,C).
decompose(A, 2, hold_object(H,O,C))    :- expand(A), A = takeout_object(H,O,C).

% 6 deliver_object(H, O, P): bring O, held in H, to person P -- approach_base transfer_object
schema(deliver_object, compound). param(deliver_object, 1, hand). param(deliver_object, 2, object).
param(deliver_object, 3, person). plannable(deliver_object).
action(deliver_object(H,O,P), deliver_object) :- hand(H), graspable(O), person(P).
action(deliver_object(H,O,P), deliver_object) :- expand(deliver_object(H,O,P)).
pre(A, graspedBy(H,O))  :- action(A, deliver_object), A = deliver_object(H,O,P).
add(A, graspedBy(P,O))  :- action(A, deliver_object), A = deliver_object(H,O,P).
add(A, emptyHand(H))    :- action(A, deliver_object), A = deliver_object(H,O,P).
add(A, baseAt(P))       :- action(A, deliver_object), A = deliver_object(H,O,P).
del(A, graspedBy(H,O))  :- action(A, deliver_object), A = deliver_object(H,O,P).
del(A, baseAt(Q))       :- action(A, deliver_object), A = deliver_object(H,O,P), place(Q), Q != P, not together(P, Q).
decompose(A, 1, approach_base(P))         :- expand(A), A = deliver_object(H,O,P).
decompose(A, 2, transfer_object(H,O,P))   :- expand(A), A = deliver_object(H,O,P).

% 11 open_container(H, C): open the door of C -- approach_base approach_arm grasp_object open_door open_hand approach_base
schema(open_container, compound). param(open_container, 1, hand). param(open_container, 2, container).
plannable(open_container).
action(open_container(H,C), open_container) :- hand(H), hasDoor(C), place(C).
action(open_container(H,C), open_container) :- expand(open_container(H,C)).
pre(A, emptyHand(H))    :- action(A, open_container), A = open_container(H,C).
pre(A, openedHand(H))   :- action(A, open_container), A = open_container(H,C).
npre(A, opened(C))      :- action(A, open_container), A = open_container(H,C).
add(A, opened(C))       :- action(A, open_container), A = open_container(H,C).
add(A, baseAt(C))       :- action(A, open_container), A = open_container(H,C).
del(A, baseAt(Q))       :- action(A, open_container), A = open_container(H,C), place(Q), Q != C, not together(C, Q).
decompose(A, 1, approach_base(C))     :- expand(A), A = open_container(H,C).
decompose(A, 2, approach_arm(H,C,C))  :- expand(A), A = open_container(H,C).
decompose(A, 3, grasp_object(H,C))    :- expand(A), A = open_container(H,C).
decompose(A, 4, open_door(H,C))       :- expand(A), A = open_container(H,C).
decompose(A, 5, open_hand(H))         :- expand(A), A = open_container(H,C).
decompose(A, 6, approach_base(C))     :- expand(A), A = open_container(H,C).

% 3 close_container(H, C): close the door of C -- approach_base approach_arm grasp_object close_door open_hand
schema(close_container, compound). param(close_container, 1, hand). param(close_container, 2, container).
plannable(close_container).
action(close_container(H,C), close_container) :- hand(H), hasDoor(C), place(C).
action(close_container(H,C), close_container) :- expand(close_container(H,C)).
pre(A, emptyHand(H))    :- action(A, close_container), A = close_container(H,C).
pre(A, openedHand(H))   :- action(A, close_container), A = close_container(H,C).
pre(A, opened(C))       :- action(A, close_container), A = close_container(H,C).
del(A, opened(C))       :- action(A, close_container), A = close_container(H,C).
add(A, baseAt(C))       :- action(A, close_container), A = close_container(H,C).
del(A, baseAt(Q))       :- action(A, close_container), A = close_container(H,C), place(Q), Q != C, not together(C, Q).
decompose(A, 1, approach_base(C))     :- expand(A), A = close_container(H,C).
decompose(A, 2, approach_arm(H,C,C))  :- expand(A), A = close_container(H,C).
decompose(A, 3, grasp_object(H,C))    :- expand(A), A = close_container(H,C).
decompose(A, 4, close_door(H,C))      :- expand(A), A = close_container(H,C).
decompose(A, 5, open_hand(H))         :- expand(A), A = close_container(H,C).

% 18 stackup_object(H, O, T, P): stack O, held in H, on T standing on P -- putup_object open_hand
schema(stackup_object, compound). param(stackup_object, 1, hand). param(stackup_object, 2, object).
param(stackup_object, 3, object). param(stackup_object, 4, place). plannable(stackup_object).
action(stackup_object(H,O,T,P), stackup_object) :- hand(H), graspable(O), tray(T), at(T,P), place(P), O != T.
action(stackup_object(H,O,T,P), stackup_object) :- expand(stackup_object(H,O,T,P)).
pre(A, graspedBy(H,O))  :- action(A, stackup_object), A = stackup_object(H,O,T,P).
pre(A, on(T,P))         :- action(A, stackup_object), A = stackup_object(H,O,T,P).
pre(A, baseAt(P))       :- action(A, stackup_object), A = stackup_object(H,O,T,P).
add(A, on(O,T))         :- action(A, stackup_object), A = stackup_object(H,O,T,P).
add(A, belowOf(T,O))    :- action(A, stackup_object), A = stackup_object(H,O,T,P).
add(A, emptyHand(H))    :- action(A, stackup_object), A = stackup_object(H,O,T,P).
add(A, openedHand(H))   :- action(A, stackup_object), A = stackup_object(H,O,T,P).
del(A, graspedBy(H,O))  :- action(A, stackup_object), A = stackup_object(H,O,T,P).
decompose(A, 1, putup_object(H,O,T,P)) :- expand(A), A = stackup_object(H,O,T,P).
decompose(A, 2, open_hand(H))          :- expand(A), A = stackup_object(H,O,T,P).

% ---------------------------------------------------------------- failure feedback ----------
% The executive's record of this command (rules/README.md): failed(N, Stage, Primitive, Compound),
% failed_when(N, State) (what was perceived then), done(N, K, Primitive) (carried out in plan N).
% Motion and execution failures say something about the plan; a precondition or effect that did
% not hold is the world disagreeing, which re-inferring the states already tells the planner.
hard(motion).  hard(execution).
expand(A) :- failed(_, _, A, _).
fl(F) :- failed_when(_, F).
fl(F) :- seen_when(_, F).
% where the base last drove to in plan N
moved(N, K, P) :- done(N, K, approach_base(P)).
moved(N, K, P) :- done(N, K, move_base(P)).
moved_on(N, K) :- moved(N, K, _), moved(N, L, _), L > K.
drove(N, P) :- moved(N, K, P), not moved_on(N, K).
% A primitive that needs the base at P found no motion although the base had not driven to P in
% that plan (it only stood near P: P's things in the workspace).  Standing there no longer counts
% as being at P, so the next plan drives to P first (its approach_base is not skipped) -- until a
% later plan has driven there.  A failure after driving there is planning.lp's business.
unsettled(P) :- failed(N, S, A, _), hard(S), pre(A, baseAt(P)), not drove(N, P), not drove_after(N, P).
drove_after(N, P) :- failed(N, _, _, _), drove(M, P), M > N.
% Where the base stands by the record: the place of the last base move carried out in this
% command, unless something moved the stance after it (a door opened from there, a base move
% that failed on the way).
stance_event(N, K) :- moved(N, K, _).
stance_event(N, K) :- done(N, K, open_door(_, _)).
stance_event(N, 1000) :- failed(N, execution, approach_base(_), _).
stance_event(N, 1000) :- failed(N, execution, move_base(_), _).
stance_later(N, K) :- stance_event(N, K), stance_event(M, _), M > N.
stance_later(N, K) :- stance_event(N, K), stance_event(N, L), L > K.
% Before a door the stance depends on the door's angle when the base stopped: the record counts
% there only when the door was open at the failure that ended that plan and is open now.
parked(P) :- moved(N, K, P), not stance_later(N, K), not hasDoor(P).
parked(P) :- moved(N, K, P), not stance_later(N, K), hasDoor(P), ended_when(N, opened(P)), init(opened(P)).
% what was perceived when plan N ended: at its failure, or when what an action revealed called for a new plan
ended_when(N, S) :- failed_when(N, S).
ended_when(N, S) :- seen_when(N, S).

% What the behavior manager said of a motion it found none for (motion_failure(N, Kind, Subject),
% blocked_by(N, Body), failed_stance(N, X, Y) in mm):
% - a movable thing was in the way of a motion about O (its grasp, say): it is in O's way until a later
%   plan has moved it, as if perception had seen it obstruct O -- the next plan relocates it first;
% - after driving to P, an arm motion there found no way with nothing movable in the way: standing there
%   does not count (unsettled/1: drive to P again), and the next base move to P avoids that stance.
%   (not the object a relocation of O was to free: it stands behind O, and moving O aside past it is a
%   matter of where the base stands or which hand moves O)
in_way(X, O) :- motion_failure(N, _, O), blocked_by(N, X), graspable(X), X != O, not relocated_after(X, N),
                not freeing(N, O, X).
% (a thing relocated to free O already, before that failure, set aside where O's obstruct no longer holds
% and still in the way: it is moved again, and the failure counts against the stance too -- from there
% O's grasp only grazes it while mostly out of reach, and moving it again alone would leave the base there)
moved_for(X, O, N) :- motion_failure(N, _, O), done(M, _, relocate_obstacle(_, X, O, _)), M <= N.
freeing(N, O, X) :- failed(N, motion, relocate_obstacle(_, O, X, _), _).
relocated_after(X, N) :- motion_failure(N, _, _), done(M, _, relocate_obstacle(_, X, _, _)), M > N.
moved_away(N) :- motion_failure(N, _, O), in_way(X, O), not moved_for(X, O, N).
unsettled(P) :- failed(N, motion, A, _), pre(A, baseAt(P)), drove(N, P), motion_failure(N, K, _), stance_bound(K),
                not moved_away(N), not drove_after(N, P).
%   The stance is ruled out for the hand that failed there (the milk beyond the left hand's reach may be
%   in the right hand's from the same stance); a failure no hand is named for rules it out for both.
failed_at(N, P, X, Y) :- failed(N, motion, A, _), pre(A, baseAt(P)), failed_stance(N, X, Y), motion_failure(N, K, _),
                         stance_bound(K), not moved_away(N).
avoid_stance(P, H, X, Y) :- failed_at(N, P, X, Y), failed_hand(N, H), hand(H).
avoid_stance(P, H, X, Y) :- failed_at(N, P, X, Y), hand(H), not hand_named(N).
hand_named(N) :- failed_hand(N, H), hand(H).
% - no base pose on the floor map let hand H reach O (no_stance about O, failed_hand H): H is stanceless for O,
%   and the hand preference above turns to the other hand
stanceless(O, H) :- motion_failure(N, no_stance, O), failed_hand(N, H), hand(H).
% the failure kinds that say something about where the base stood (not "the message lacked a goal")
stance_bound(unreachable). stance_bound(blocked). stance_bound(no_way).

% ---------------------------------------------------------------- decomposition plumbing ----
expand(B) :- expand(A), decompose(A, _, B).
% which hand an action instance uses (for the hand preference)
uses(A, H) :- pre(A, emptyHand(H)).
uses(A, H) :- pre(A, graspedBy(H, _)), hand(H).

% ---------------------------------------------------------------- constraint inheritance ----
% A social constraint bound to a compound action flows down to its sub-actions: through every
% compound one, and onto a primitive one when the primitive's kind takes that key (Figure 9:
% hold_object's affordance goes to approach_arm, not to approach_base or close_hand).
inherits(affordance, approach_arm).
inherits(robot_group, approach_arm).     inherits(robot_group, transfer_object).
inherits(goal_position, transfer_object).
% ... and onto a sibling: shares(Key, N, M) -- a primitive of kind N takes Key from a primitive of kind M
% within the same compound action (the base move of deliver_object stands for where its handover goes:
% the person's extended hand, or where they reach)
shares(goal_position, approach_base, transfer_object).
inherits(target_object, approach_arm).   inherits(target_object, transfer_object).
inherits(target_object, pour_object).
