"""Formation flight in closed loop: a leader on a scripted track, a follower holding a trail
station on it, both in one frozen turbulence field (see ``docs/formation.md``)."""
