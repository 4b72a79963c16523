% goals.lp -- the goal of a request (DESIGN.md Table 1).
%
% Inputs : request/2, request_kind/2, request_place/3 (reasoner.grammar: request(give, Class),
%          request_kind(Class, Kind) from an adjective, request_place(Class, Property, PlaceClass)
%          from a place phrase), states (states.lp: person/1, inCont/2, graspedBy/2, in/2, on/2),
%          ontology facts (isa/2, subclass/2, suits/2, posX/2, posY/2, locatedIn/2, locatedOn/2), percepts (rpose/5, pose/7,
%          base/3), context facts (requester/1: who asked).
% Outputs: goal/1 (a state atom), target/2 (requested class -> the individual chosen),
%          unmet/2 (requested class -> why nothing was chosen: not_a_thing, nothing_in_scene,
%          cannot_be_carried, not_of_kind, not_there, no_person).
%
% A request names a class.  Its candidates are the scene's individuals of that class that have
% every kind the command adds ("a hot coffee") and stand at one of the places it names ("the
% juice from the fridge"); the suitable ones come first, then the nearest to the robot (then the
% first by name, so the answer is unique).  A drink goes into "some cup" (inContGeneric(obj_cup,
% D)) when the scene has cups; otherwise the thing itself is handed to the person.

#defined isa/2. #defined request/2. #defined requester/1. #defined posX/2. #defined posY/2. #defined subclass/2.
#defined rpose/5. #defined pose/7. #defined base/3. #defined suits/2.
#defined request_kind/2. #defined request_place/3. #defined in/2. #defined on/2. #defined locatedIn/2. #defined locatedOn/2.

% Things one can ask for: physical objects and drinks.
requestable(C) :- request(_, C), subclass(C, object).
requestable(C) :- request(_, C), subclass(C, drink).
requestable(C) :- request(_, C), C = (object; drink).
drink_class(C) :- requestable(C), subclass(C, drink).
drink_class(drink) :- requestable(drink).
% "something hot": a thing asked for as a kind of drink is a drink too.
drink_class(C) :- requestable(C), request_kind(C, K), subclass(K, drink).

scene_thing(I) :- isa(I, object).
scene_thing(I) :- isa(I, drink).
% Furniture stays where it is: it is no candidate for bringing.
portable(I) :- scene_thing(I), not isa(I, furniture).
of_class(C, I) :- request(give, C), requestable(C), isa(I, C), portable(I).

% An adjective narrows the class: the thing must be of every kind the command adds.
fits(C, I) :- of_class(C, I), isa(I, K) : request_kind(C, K).

% A place phrase narrows further (several request_place facts of one class are alternatives:
% "from the fridge" is in or on it); the properties stand for the states states.lp infers.
% At the place: in / on an individual of the place's class (locatedIn -> in/2, locatedOn -> on/2).
at_place(C, I) :- fits(C, I), request_place(C, locatedIn, P), in(I, J), isa(J, P).
at_place(C, I) :- fits(C, I), request_place(C, locatedOn, P), on(I, J), isa(J, P).
% The juice taken "from the fridge" stays the one meant while the robot carries it away (the goal
% is inferred again after every action):
% at the place also where the scene puts it (the ontology's locatedIn / locatedOn).
at_place(C, I) :- fits(C, I), request_place(C, locatedIn, P), locatedIn(I, J), isa(J, P).
at_place(C, I) :- fits(C, I), request_place(C, locatedOn, P), locatedOn(I, J), isa(J, P).

% The candidates: what fits the words, and is at the place when the command names one.
placed(C) :- request_place(C, _, _).
candidate(C, I) :- fits(C, I), not placed(C).
candidate(C, I) :- at_place(C, I).
some_candidate(C) :- candidate(C, _).
some_of_class(C) :- of_class(C, _).
some_fit(C) :- fits(C, _).

% Who receives: the one the context names, else the first person of the scene.
recipient(P) :- requester(P).
recipient(P) :- person(P), not requester(_), not person_before(P).
person_before(P) :- person(P), person(Q), Q < P.

% A drink is poured into a cup when the scene has a cup to pour into.
cup_available :- isa(K, cup), scene_thing(K).
pour_request(C) :- drink_class(C), cup_available.

% Suitability: a drink is suitable when a cup it is served in is here; a cup when it is empty;
% nothing is suitable that the person already holds.
has_suitable_cup(D) :- isa(D, DC), suits(DC, CC), isa(K, CC), isa(K, cup).
unsuitable(I) :- candidate(C, I), pour_request(C), not has_suitable_cup(I).
unsuitable(I) :- candidate(_, I), isa(I, cup), inCont(I, _).
unsuitable(I) :- candidate(_, I), recipient(P), graspedBy(P, I).
score(I, 1) :- unsuitable(I).
score(I, 0) :- candidate(_, I), not unsuitable(I).

% Nearness: squared floor distance to the robot (robot frame if seen, else world, else the scene file).
robot_at(X, Y) :- base(X, Y, _).
robot_at(0, 0) :- not base(_, _, _).
dist(I, X*X + Y*Y) :- candidate(_, I), rpose(I, X, Y, _, _).
dist(I, (X-BX)**2 + (Y-BY)**2) :- candidate(_, I), not rpose(I, _, _, _, _), pose(I, X, Y, _, _, _, _), robot_at(BX, BY).
dist(I, (X-BX)**2 + (Y-BY)**2) :- candidate(_, I), not rpose(I, _, _, _, _), not pose(I, _, _, _, _, _, _),
                                  posX(I, X), posY(I, Y), robot_at(BX, BY).
located(I) :- dist(I, _).
dist(I, 999999999) :- candidate(_, I), not located(I).

% The chosen one: least (score, distance, name).
beaten(C, I) :- candidate(C, I), candidate(C, J), J != I, score(I, SI), score(J, SJ), dist(I, DI), dist(J, DJ),
                (SJ, DJ, J) < (SI, DI, I).
target(C, I) :- candidate(C, I), not beaten(C, I).

% The goal: the drink in some cup, or the thing in the person's hand.
goal(inContGeneric(obj_cup, I)) :- target(C, I), pour_request(C).
goal(graspedBy(P, I)) :- target(C, I), request(give, C), not pour_request(C), recipient(P).

% Why no goal (reasoner.knowledge turns these into a GoalError).
unmet(C, not_a_thing) :- request(_, C), not requestable(C).
unmet(C, nothing_in_scene) :- requestable(C), not some_of_class(C), not fixed_only(C).
unmet(C, cannot_be_carried) :- fixed_only(C).
fixed_only(C) :- requestable(C), not some_of_class(C), isa(I, C), scene_thing(I).
unmet(C, not_of_kind) :- some_of_class(C), not some_fit(C).
unmet(C, not_there) :- some_fit(C), not some_candidate(C).
unmet(C, no_person) :- request(give, C), some_candidate(C), not pour_request(C), not recipient(_).

#show goal/1. #show target/2. #show unmet/2.
