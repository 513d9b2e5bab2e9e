# a hand-written maze controller that knows the map (shortest path over the maze's cells,
# then greedy-velocity steering to the next cell's centre): a reference for goal tasks
kind: scripted
gain: 5.0
