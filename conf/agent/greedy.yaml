# hand-coded greedy-velocity controller (reads the game state; ignores red creeps)
kind: greedy
gain: 5.0
