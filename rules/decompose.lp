% decompose.lp -- DecodePlan: planned actions -> primitive actions, with inherited constraints.
%
% Inputs : actions.lp, step/2 (Index, planned action instance), init/1 (the states planned from),
%          constraint/3 (Kind, Key, Value: a social constraint on every action of that kind),
%          bound/3 (Index, Key, Value: a constraint bound to one planned step), bound/4 (Index,
%          Kind, Key, Value: the knowledge manager's binding, for actions of Kind within step Index).
% Outputs: prim/4 (Index, Order, primitive instance, its name), skipped/3 (Index, Order, instance),
%          pcon/4 (Index, Order, Key, Value), node/4 (Position, Depth, instance, Index).
%
% A primitive whose effects already hold when its turn comes is skipped (the robot already at
% the table needs no approach_base): the state is followed through the primitives of each step,
% starting from the planned state before that step.
% Parts  : base (the instances of the plan's steps, when the plan comes as facts), decode (the rest).
%          In a room with few movable things the task planner's own grounding already holds the
%          tree of every plannable instance (planning.lp's expand_upto): planner/decompose.py decodes
%          a plan it has just made there, grounding only decode with step/2 and the constraints,
%          instead of the library once more.

#defined shares/3.  #defined step/2.  #defined constraint/3.  #defined bound/3.  #defined bound/4.  #defined maybe/1.  #defined avoid_stance/4.

#program base.
expand(A) :- step(_, A).
maybe(F) :- initially(F).

#program decode.

% ---- the tree of each planned step; a position is T*100^3 + I1*100^2 + I2*100 + I3
node(T * 1000000, 0, A, T) :- step(T, A).
node(P + I * (100 ** (2 - D)), D + 1, B, T) :- node(P, D, A, T), decompose(A, I, B), D < 3.
child(P, C) :- node(P, D, A, T), node(C, D + 1, B, T), decompose(A, I, B), C = P + I * (100 ** (2 - D)).
leaf(P, B, T) :- node(P, _, B, T), action(B, N), schema(N, primitive).
order(P, K) :- leaf(P, _, T), K = #count { Q : leaf(Q, _, T), Q < P }.

% ---- the planned state before each step (compound effects)
cs(F, 0) :- initially(F).
cs(F, T) :- step(T, A), add(A, F).
cs(F, T) :- cs(F, T - 1), step(T, A), not del(A, F).

% ---- the state through the primitives of step T
ps(F, T, 0) :- cs(F, T - 1), step(T, _).
at_k(T, K, B) :- leaf(P, B, T), order(P, K).
effectful(B) :- add(B, _).
effectful(B) :- del(B, _).
skipped(T, K, B) :- at_k(T, K, B), effectful(B), ps(F, T, K) : add(B, F); not ps(F, T, K) : del(B, F).
ps(F, T, K + 1) :- at_k(T, K, B), not skipped(T, K, B), add(B, F).
ps(F, T, K + 1) :- at_k(T, K, B), ps(F, T, K), skipped(T, K, B).
ps(F, T, K + 1) :- at_k(T, K, B), ps(F, T, K), not skipped(T, K, B), not del(B, F).
prim(T, K, B, N) :- at_k(T, K, B), not skipped(T, K, B), action(B, N).

% ---- constraints: by kind anywhere in the tree, by binding on the planned step, then inherited
has(P, Key, V) :- node(P, _, A, _), action(A, N), constraint(N, Key, V).
has(P, Key, V) :- node(P, 0, _, T), bound(T, Key, V).
has(P, Key, V) :- node(P, _, A, T), action(A, N), bound(T, N, Key, V).
has(C, Key, V) :- has(P, Key, V), child(P, C), node(C, _, B, _), action(B, N), schema(N, compound).
has(C, Key, V) :- has(P, Key, V), child(P, C), node(C, _, B, _), action(B, N), schema(N, primitive), inherits(Key, N).
has(C, Key, V) :- shares(Key, N, M), child(P, C), node(C, _, B, _), action(B, N), child(P, D), node(D, _, E, _), action(E, M),
                  has(D, Key, V).
pcon(T, K, Key, V) :- leaf(P, B, T), order(P, K), has(P, Key, V), not skipped(T, K, B).
% a base move to P stays off the stances where an arm motion at P found no way by a hand it serves: a
% hand that a step from this one on uses before the next base move (actions.lp avoid_stance/4); a base
% move that serves no hand stays off them all
step_hand(T, H) :- step(T, A), uses(A, H), hand(H).
drives(V) :- prim(V, _, approach_base(_), _).
drives(V) :- prim(V, _, move_base(_), _).
drive_between(T, U) :- step(T, _), step_hand(U, _), drives(V), T < V, V <= U.
serves(T, H) :- step(T, _), step_hand(U, H), U >= T, not drive_between(T, U).
serves_some(T) :- serves(T, _).
stance_for(T, H) :- serves(T, H).
stance_for(T, H) :- step(T, _), hand(H), not serves_some(T).
pcon(T, K, avoid_stance, s(X, Y)) :- prim(T, K, B, N), B = approach_base(P), avoid_stance(P, H, X, Y), stance_for(T, H).
pcon(T, K, avoid_stance, s(X, Y)) :- prim(T, K, B, N), B = move_base(P), avoid_stance(P, H, X, Y), stance_for(T, H).

#show prim/4.  #show skipped/3.  #show pcon/4.  #show node/4.
