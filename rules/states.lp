% states.lp -- the current states of the world (paper Fig. 3) from percepts and knowledge.
%
% Inputs : percept facts (rules/README.md: pose/7, rpose/5, lpos/5, aabb/7, abox/8, base/3, gripper/2,
%          contact/3, hand/4, shoulder/4, door/2, person_hand/5, person_shoulder/5, particles/3),
%          ontology facts (isa/2, armReach/2, shoulderX/2.., locatedIn/2, locatedOn/2, doorAngle/2, opensToward/2),
%          context facts (extendedHand/2).
% Outputs: openedHand/1, emptyHand/1, graspedBy/2, inWorkspace/2, reachable/1, obstruct/2,
%          inCont/2, inContGeneric/2, belowOf/2, in/2, on/2, opened/1, closed/1, ajar/1, handExtended/2,
%          visible/1.
% Units  : integer millimetres and centi-degrees.  Robot frame: x forward, y left.

#defined pose/7. #defined rpose/5. #defined aabb/7. #defined abox/8. #defined base/3.
#defined gripper/2. #defined contact/3. #defined hand/4. #defined shoulder/4. #defined door/2.
#defined person_hand/5. #defined person_shoulder/5. #defined particles/3. #defined lpos/5. #defined opensToward/2.
#defined extendedHand/2. #defined locatedIn/2. #defined locatedOn/2. #defined doorAngle/2.
#defined isa/2. #defined armReach/2. #defined shoulderX/2. #defined shoulderY/2. #defined shoulderZ/2.

% Thresholds a researcher may tune.
#const open_mm = 40.          % a gripper at least this wide is open
#const door_open_cdeg = 4500. % a door opened at least 45 degrees lets an arm reach in
#const door_closed_cdeg = 300.% a door within 3 degrees of its frame is closed
#const extend_mm = 300.       % a person's hand this far (horizontally) from the shoulder is held out
#const drop_mm = 450.         % ... and not lower than this below the shoulder (an arm hanging down is not held out)
#const fill_pct = 10.         % a container holding this share of a drink's particles contains it
#const lane_mm = 90.          % a nearer object less than this to the side blocks the way
#const level_mm = 150.        % ... when it stands on about the same level
#const touch_mm = 30.         % an object this close above a support stands on it
#const person_grasp_mm = 120. % an object this close to a person's hand is held by the person
#const grip_margin_mm = 70.   % ... or the hand this close to the object's bounds (a 45 mm palm under it, a little gap)
#const let_go_mm = 120.       % ... or, once no gripper and no support carries the object, this close to its bounds
#const side_mm = 60.          % an object this much nearer one shoulder (across the robot) is on that hand's side

robot_hand(H) :- isa(H, robot_hand).
person(P) :- isa(P, person).
thing(O) :- isa(O, object).

% --- hands ---------------------------------------------------------------------------------
% A gripper is open when its fingers are apart and it is not closed on something (fingers
% closed on a mug stay wider than open_mm: that hand is closed, not open).
openedHand(H) :- robot_hand(H), gripper(H, W), W >= open_mm, not holds_something(H).
% Both fingers touch O: the hand holds O.
graspedBy(H, O) :- robot_hand(H), contact(H, f1, O), contact(H, f2, O).
holds_something(H) :- graspedBy(H, _).
% A hand that holds nothing is empty.
emptyHand(H) :- robot_hand(H), not holds_something(H).
% A person holds what their hand is at: the hand within the object's bounds (grown by a margin),
% or near its centre when no bounds are seen -- unless furniture carries the object.
graspedBy(P, O) :- person_hand(P, _, HX, HY, HZ), aabb(O, X0, Y0, Z0, X1, Y1, Z1), portable_thing(O),
                   X0 - grip_margin_mm <= HX, HX <= X1 + grip_margin_mm, Y0 - grip_margin_mm <= HY,
                   HY <= Y1 + grip_margin_mm, Z0 - grip_margin_mm <= HZ, HZ <= Z1 + grip_margin_mm.
graspedBy(P, O) :- person_hand(P, _, HX, HY, HZ), centre(O, X, Y, Z), portable_thing(O), not aabb(O, _, _, _, _, _, _),
                   (X-HX)**2 + (Y-HY)**2 + (Z-HZ)**2 <= person_grasp_mm**2.
% An object that no gripper holds, that stands on nothing and is in nothing stays up only in a hand: the person
% holds it when a hand is near its bounds (a palm under a cup whose handle rests on the forearm;
% an open finger may still touch it).
graspedBy(P, O) :- person_hand(P, _, HX, HY, HZ), aabb(O, X0, Y0, Z0, X1, Y1, Z1), portable_thing(O),
                   not gripped(O), not rests_on(O, _), not in(O, _),
                   X0 - let_go_mm <= HX, HX <= X1 + let_go_mm, Y0 - let_go_mm <= HY,
                   HY <= Y1 + let_go_mm, Z0 - let_go_mm <= HZ, HZ <= Z1 + let_go_mm.
gripped(O) :- robot_hand(H), contact(H, f1, O), contact(H, f2, O).
portable_thing(O) :- thing(O), not isa(O, furniture), not on_furniture(O).
on_furniture(O) :- on(O, S), isa(S, furniture).
% Holding a tray holds what stands on it (formal serving hands over the tray with the milk).
graspedBy(P, O) :- graspedBy(P, T), isa(T, tray), belowOf(T, O), P != O.

% --- where things are ----------------------------------------------------------------------
seen(O) :- pose(O, _, _, _, _, _, _).
seen(O) :- rpose(O, _, _, _, _).
seen(O) :- aabb(O, _, _, _, _, _, _).
% Perception may report what a closed door hides (a simulator knows); it is not visible then.
visible(O) :- seen(O), not hidden(O).
hidden(O) :- in(O, C), closed(C).
% The centre of an object: of its bounds if seen, else its pose.
centre(O, (X0+X1)/2, (Y0+Y1)/2, (Z0+Z1)/2) :- aabb(O, X0, Y0, Z0, X1, Y1, Z1).
centre(O, X, Y, Z) :- pose(O, X, Y, Z, _, _, _), not aabb(O, _, _, _, _, _, _).

% inWorkspace(O, H): O is within the arm's reach of hand H (robot frame, shoulder from the ontology).
inWorkspace(O, H) :- robot_hand(H), rpose(O, X, Y, Z, _), thing(O), armReach(H, R),
                     shoulderX(H, SX), shoulderY(H, SY), shoulderZ(H, SZ),
                     (X-SX)**2 + (Y-SY)**2 + (Z-SZ)**2 <= R**2.
% Without a robot-frame pose, the perceived shoulder and the world pose tell the same.
inWorkspace(O, H) :- robot_hand(H), not rpose(O, _, _, _, _), pose(O, X, Y, Z, _, _, _), thing(O),
                     shoulder(H, SX, SY, SZ), armReach(H, R),
                     (X-SX)**2 + (Y-SY)**2 + (Z-SZ)**2 <= R**2.
% A person holding a hand out within an arm's reach is in the workspace: the handover can happen
% from where the robot stands (no drive to the person).
inWorkspace(P, H) :- robot_hand(H), person(P), handExtended(P, S), person_hand(P, S, X, Y, Z),
                     shoulder(H, SX, SY, SZ), armReach(H, R), (X-SX)**2 + (Y-SY)**2 + (Z-SZ)**2 <= R**2.
reachable(O) :- inWorkspace(O, _).
% sideOf(O, H): O stands on H's side of the robot (nearer H's shoulder across the robot than the other
% hand's, by more than side_mm): the hand to take it with, so no arm reaches across the body.
sideOf(O, H) :- robot_hand(H), robot_hand(G), G != H, rpose(O, _, Y, _, _), thing(O), not isa(O, furniture),
                shoulderY(H, SH), shoulderY(G, SG), |Y - SG| - |Y - SH| > side_mm.
% Doors: the perceived angle, else the scene's initial one.
door_angle(C, A) :- door(C, A).
door_angle(C, A) :- doorAngle(C, A), not door(C, _).
opened(C) :- door_angle(C, A), A >= door_open_cdeg.
closed(C) :- door_angle(C, A), A <= door_closed_cdeg.
ajar(C) :- door_angle(C, _), not opened(C), not closed(C).

% in(O, C): O is inside container C -- seen inside its bounds, or known to be there and not seen.
% Cups and packagings hold drinks (inCont/2), not things: a tray carried under a milk carton is
% not "in" the carton even when the tray's centre falls within the carton's bounds.
in(O, C) :- thing(O), isa(C, container), O != C, centre(O, X, Y, Z),
            aabb(C, X0, Y0, Z0, X1, Y1, Z1), X0 < X, X < X1, Y0 < Y, Y < Y1, Z0 < Z, Z < Z1,
            not isa(C, cup), not isa(C, packaging), not in_hand(O).
% What a robot hand holds is in the hand, not in the container it is being taken out of.
in_hand(O) :- graspedBy(H, O), robot_hand(H).
in(O, C) :- locatedIn(O, C), not seen(O).

% on(O, S): O stands on S (its bottom just above S's top, its centre over S) -- directly: the milk
% on a tray on the table stands on the tray, not on the table.
rests_on(O, S) :- thing(O), thing(S), O != S, aabb(O, _, _, OZ0, _, _, _), centre(O, X, Y, _),
                  aabb(S, SX0, SY0, _, SX1, SY1, SZ1), SX0 < X, X < SX1, SY0 < Y, Y < SY1,
                  OZ0 >= SZ1 - touch_mm, OZ0 <= SZ1 + touch_mm, not in(O, S).
on(O, S) :- rests_on(O, S), not rests_on_between(O, S).
rests_on_between(O, S) :- rests_on(O, T), rests_on(T, S).
on(O, S) :- locatedOn(O, S), not seen(O).
% belowOf(T, O): the tray T carries O (paper: belowOf(obj_tray, obj_milk)).
belowOf(T, O) :- isa(T, tray), on(O, T).

% obstruct(O1, O2): O1 blocks the way to O2 -- both in the same open container, O1 nearer its
% opening, in the same lane (across the opening) and on about the same level.  Judged in the
% container's own frame (lpos/5; the ontology says which way it opens, opensToward/2), so that
% where the robot stands does not change it.  Inside a closed container the arrangement is
% unknown, so nothing is inferred until the door is open and the contents are seen.
% front(O, C, F, L, Z): F how far O stands toward C's opening, L across it, Z up (mm).
front(O, C, -X, Y, Z) :- lpos(O, C, X, Y, Z), opensToward(C, "-x").
front(O, C, X, -Y, Z) :- lpos(O, C, X, Y, Z), opensToward(C, "+x").
front(O, C, -Y, -X, Z) :- lpos(O, C, X, Y, Z), opensToward(C, "-y").
front(O, C, Y, X, Z) :- lpos(O, C, X, Y, Z), opensToward(C, "+y").
obstruct(O1, O2) :- in(O1, C), in(O2, C), O1 != O2, opened(C),
                    front(O1, C, F1, L1, Z1), front(O2, C, F2, L2, Z2),
                    F1 > F2, |L1-L2| < lane_mm, |Z1-Z2| < level_mm.
% ... a container the ontology gives no opening side: as the robot sees it (nearer the robot).
obstruct(O1, O2) :- in(O1, C), in(O2, C), O1 != O2, opened(C), not opensToward(C, _),
                    rpose(O1, X1, Y1, Z1, _), rpose(O2, X2, Y2, Z2, _),
                    X1 < X2, |Y1-Y2| < lane_mm, |Z1-Z2| < level_mm.

% --- drinks --------------------------------------------------------------------------------
drink(D) :- isa(D, drink).
total(D, T) :- drink(D), T = #sum { N, In : particles(D, In, N), In != spilled }, T > 0.
% inCont(C, D): container C holds (a good share of) drink D.
inCont(C, D) :- particles(D, C, N), C != spilled, total(D, T), N*100 >= T*fill_pct.
% Without particle percepts, a drink that is its own package holds itself (the juice box).
inCont(D, D) :- drink(D), isa(D, packaging), not particles(D, _, _).
% inContGeneric(C, D): a cup holds D; obj_cup also stands for "some cup" (paper Table 1).
inContGeneric(C, D) :- inCont(C, D), isa(C, cup).
inContGeneric(obj_cup, D) :- inContGeneric(C, D).

% --- people --------------------------------------------------------------------------------
% A person holds a hand out: said in the context, or seen far from the shoulder at about its height.
% What the user said holds until perception tells otherwise: a stated extended hand counts only
% for a hand that is not seen (in simulation the stated situation is acted out, rules/situation.lp,
% and then seen; if the person later withdraws the hand, perception wins).
handExtended(P, S) :- extendedHand(P, S), not person_hand(P, S, _, _, _).
handExtended(P, S) :- person_hand(P, S, HX, HY, HZ), person_shoulder(P, S, SX, SY, SZ),
                      (HX-SX)**2 + (HY-SY)**2 >= extend_mm**2, HZ >= SZ - drop_mm.

#show openedHand/1. #show emptyHand/1. #show graspedBy/2. #show inWorkspace/2. #show reachable/1.
#show sideOf/2. #show obstruct/2. #show inCont/2. #show inContGeneric/2. #show belowOf/2. #show in/2. #show on/2.
#show opened/1. #show closed/1. #show ajar/1. #show handExtended/2. #show visible/1.
