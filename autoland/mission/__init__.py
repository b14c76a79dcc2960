"""Missions: the whole flight as data (take-off, route points, return home, landing)."""
