% planning.lp -- incremental (multi-shot) planning over the action library of actions.lp.
%
% Inputs : actions.lp (action/2, pre/2, npre/2, add/2, del/2, derived/2,3, plannable/1, uses/2,
%          prefers/2, initially/1, hard/1), goal/1 (the knowledge manager's goal atoms),
%          failed/4, failed_when/2 (what failed earlier in this command, and what was perceived
%          then: the system manager's failure feedback).
% Outputs: occurs/2 (action instance, step), goal_unreachable/1, relaxed_ok/1 (lower bound),
%          rgrew/1 (the relaxed level at t holds more than the one before),
%          avoid/1 (planned actions not to plan again), prune_on/0 (the object relevance pruning
%          is in force).
%          expand/1 (every plannable instance, with at most expand_upto movable things: actions.lp
%          instantiates its decomposition too, so that DecodePlan decodes the plan in this
%          grounding, decompose.lp's part decode).
% Parts  : base (once), step(t) and check(t) for t = 1, 2, ..., with relax(t) (the relaxed levels)
%          until relaxed_ok(t); #external query(t) asks for the goal at t (planner/task.py assigns
%          it and releases it at the next horizon).
%
% Why it stays small: (1) relaxed reachability instantiates only actions whose preconditions may
% hold; (2) backward relevance from the goal keeps only actions that add a needed fluent or delete
% a fluent a needed action must not see; (3) only those fluents are tracked over time; (4) relaxed
% levels (deletes ignored, negative preconditions needing a delete) give a horizon lower bound,
% so horizons that cannot reach the goal are not searched.

#defined goal/1.  #defined npre/2.  #defined del/2.  #defined derived/2.  #defined derived/3.
#defined failed/4.  #defined failed_when/2.  #defined hard/1.  #defined prefers/2.

#program base.
% the tree of every plannable instance (decompose/3 and its sub-actions' conditions and effects), so
% that DecodePlan of the plan found needs no grounding of the library of its own: a few facts more in
% a room with a few movable things; not with many (a reach checks every movable thing in front of its
% object: the trees grow with their square), where DecodePlan grounds the library for the plan alone
#const expand_upto = 8.
expand(A) :- action(A, N), plannable(N), #count { X : graspable(X) } <= expand_upto.

% ---- relaxed reachability (it also instantiates the library through maybe/1)
maybe(F) :- initially(F).
% (a chain over numbered preconditions, so that the grounder decides it: no search needed)
pre_no(A, I, F) :- pre(A, F), I = #count { G : pre(A, G), G <= F }.
pre_n(A, N) :- action(A, _), N = #count { F : pre(A, F) }.
met(A, 0) :- action(A, N), plannable(N).
met(A, I) :- met(A, I - 1), pre_no(A, I, F), maybe(F).
reach(A) :- met(A, N), pre_n(A, N).
maybe(F) :- reach(A), add(A, F).
maybe(F) :- derived(F, G), maybe(G).
maybe(F) :- derived(F, G1, G2), maybe(G1), maybe(G2).

% ---- object relevance: the goal's objects and what the initial state links to them through
% objects that are no anchor (the milk -> the juice in front of it -> ...; not through the fridge
% to everything in it).  Only with prune_objects=1, and only when the pruned actions keep a relaxed
% way to the goal (pruned_short below): planner/task.py retries with 0 (complete) before it
% reports that no plan exists.
#const prune_objects = 1.
prune_on :- prune_objects = 1, not pruned_short.
robj(X) :- anchor(X).
robj(X) :- goal(F), about(F, X).
robj(X) :- goal(F), derived(F, G), about(G, X).
robj(X) :- goal(F), derived(F, G, _), about(G, X).
robj(X) :- goal(F), derived(F, _, G), about(G, X).
robj(Y) :- robj(X), not anchor(X), initially(F), about(F, X), about(F, Y).
aarg(A, X) :- reach(A), pre(A, F), about(F, X).
aarg(A, X) :- reach(A), npre(A, F), about(F, X).
aarg(A, X) :- reach(A), add(A, F), about(F, X).
aarg(A, X) :- reach(A), del(A, F), about(F, X).
ok(A) :- reach(A), not prune_on, not avoid(A).
ok(A) :- reach(A), prune_on, not avoid(A), robj(X) : aarg(A, X).

% The pruned actions' relaxed fixpoint: the relevance and the relaxed levels below, for the pruned
% actions, without the steps.  A goal outside it means the pruned search would only find, level by
% level, that its relaxed levels stop short of the goal, and then search again without pruning: so
% the grounder decides it here and the search is complete from the start (the same program as
% prune_objects=0).
pok(A) :- reach(A), not avoid(A), robj(X) : aarg(A, X).
prel(F) :- goal(F).
prel(G) :- prel(F), derived(F, G).
prel(G1; G2) :- prel(F), derived(F, G1, G2).
puse(A) :- pok(A), add(A, F), prel(F).
pnegrel(F) :- puse(A), npre(A, F), maybe(F).
puse(A) :- pok(A), del(A, F), pnegrel(F).
prel(F) :- puse(A), pre(A, F).
ptrack(F) :- prel(F).
ptrack(F) :- pnegrel(F).
pfix(F) :- initially(F), ptrack(F).
pfix(neg(F)) :- pnegrel(F), not initially(F).
pfix(F) :- derived(F, G), pfix(G).
pfix(F) :- derived(F, G1, G2), pfix(G1), pfix(G2).
pfix(F) :- puse(A), pfix(G) : pre(A, G); pfix(neg(G)) : npre(A, G); add(A, F), ptrack(F).
pfix(neg(F)) :- puse(A), pfix(G) : pre(A, G); pfix(neg(G)) : npre(A, G); del(A, F), pnegrel(F).
pruned_short :- goal(F), not pfix(F).

% ---- failure feedback: a planned action whose same primitive failed the same hard way twice in
% this command, in the same world, is not planned again (the first failure already changed the
% plan where a rule knows how: actions.lp's unsettled/1); the planner finds another way (the
% other hand, another cup, ...) or proves there is none.  The same world: no state about the
% primitive's objects (its hand, object, place) was perceived at one failure and not at the
% other -- the door had swung shut the first time, say.
twice(M, N, C) :- failed(M, S, P, C), failed(N, S, P, C), M < N, hard(S).
fobj(N, X) :- failed(N, _, P, _), pre(P, F), about(F, X).
fobj(N, X) :- failed(N, _, P, _), add(P, F), about(F, X).
fobj(N, X) :- failed(N, _, P, _), del(P, F), about(F, X).
changed(M, N) :- twice(M, N, _), fobj(N, X), failed_when(M, F), not failed_when(N, F), about(F, X).
changed(M, N) :- twice(M, N, _), fobj(N, X), failed_when(N, F), not failed_when(M, F), about(F, X).
avoid(C) :- twice(M, N, C), not changed(M, N).

% ---- backward relevance from the goal
rel(F) :- goal(F).
rel(G) :- rel(F), derived(F, G).
rel(G1; G2) :- rel(F), derived(F, G1, G2).
use(A) :- ok(A), add(A, F), rel(F).
negrel(F) :- use(A), npre(A, F), maybe(F).
use(A) :- ok(A), del(A, F), negrel(F).
rel(F) :- use(A), pre(A, F).
track(F) :- rel(F).
track(F) :- negrel(F).

% ---- relaxed levels for the horizon lower bound (level 0 = the initial state)
rlev(F, 0) :- initially(F), track(F).
rlev(neg(F), 0) :- negrel(F), not initially(F).
rlev(F, 0) :- derived(F, G), rlev(G, 0).
rlev(F, 0) :- derived(F, G1, G2), rlev(G1, 0), rlev(G2, 0).
goal_unreachable(F) :- goal(F), not maybe(F).

% ---- the initial state (tracked fluents only)
holds(F, 0) :- initially(F), track(F).
true(F, 0) :- holds(F, 0).
true(F, 0) :- derived(F, G), true(G, 0), rel(F).
true(F, 0) :- derived(F, G1, G2), true(G1, 0), true(G2, 0), rel(F).

#program step(t).
% prefer the hand the action library prefers for the action when both would do (deterministic,
% single-threaded search): the one on the side of what it takes (actions.lp prefers/2)
#heuristic occurs(A, t) : use(A), prefers(A, H). [1, true]

#program relax(t).
% relaxed levels (monotone: no choice, the grounder decides them), grounded with step(t) up to the
% first horizon whose level holds the goal (relaxed_ok/1), not after it: the bound is known then
rok(A, t) :- use(A), rlev(F, t-1) : pre(A, F); rlev(neg(F), t-1) : npre(A, F).
rlev(F, t) :- rlev(F, t-1).
rlev(F, t) :- rok(A, t), add(A, F), track(F).
rlev(neg(F), t) :- rok(A, t), del(A, F), negrel(F).
rlev(F, t) :- derived(F, G), rlev(G, t).
rlev(F, t) :- derived(F, G1, G2), rlev(G1, t), rlev(G2, t).
relaxed_ok(t) :- rlev(F, t) : goal(F).
% the level grew (a level that did not, without the goal, is the fixpoint: the goal is unreachable)
rgrew(t) :- rlev(F, t), not rlev(F, t-1).

#program step(t).
% one action per step, only relevant ones
1 { occurs(A, t) : use(A) } 1.
:- occurs(A, t), pre(A, F), not true(F, t-1).
:- occurs(A, t), npre(A, F), true(F, t-1).
holds(F, t) :- occurs(A, t), add(A, F), track(F).
holds(F, t) :- holds(F, t-1), not gone(F, t).
gone(F, t) :- occurs(A, t), del(A, F), not add(A, F), track(F).
true(F, t) :- holds(F, t).
true(F, t) :- derived(F, G), true(G, t), rel(F).
true(F, t) :- derived(F, G1, G2), true(G1, t), true(G2, t), rel(F).

#program check(t).
#external query(t).
:- query(t), goal(F), not true(F, t).

#show occurs/2.
