"""The live view: the board beside each Shepherd's Q-field, in a window or a video."""
