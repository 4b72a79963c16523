% situation.lp -- how situation facts a user states show up in the simulated world.
%
% Inputs : context facts (--context / a scenario's `context`), e.g. extendedHand(obj_human, right).
% Outputs: world(Individual, Property, Value): the scene's ontology property `Property` of
%          `Individual` is set to `Value` before the simulator builds the scene, so that what the
%          user says and what perception then sees agree (the person really holds the hand out).
% Add a line here for a new kind of stated situation; no Python changes.

#defined extendedHand/2. #defined doorLeftOpen/1.

% "The person reaches out with the right hand": the arm of the person is put forward.
world(P, extendsHand, S) :- extendedHand(P, S).
% "The fridge door was left open": the door starts at 90 degrees.
world(C, doorAngle, 90) :- doorLeftOpen(C).

#show world/3.
