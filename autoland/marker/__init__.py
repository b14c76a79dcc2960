"""The ring + triangle landing target of seed 001: the target as data, its rendering, the
detector and the pose from the rings and the triangle."""
