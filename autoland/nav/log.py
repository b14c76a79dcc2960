"""The filter navigator's record of what happened: events, update counts, innovations."""

from __future__ import annotations


class NavLog:
    """Events, counts and (optionally) innovations of one navigator run.

    Parameters
    ----------
    record_innovations : bool
        Keep (t [s], kind, NIS [-], dof [-], accepted) of every update in ``innovations``.

    Attributes
    ----------
    events : list of (float, str)
        (time [s], what happened).
    stats : dict
        Counts of accepted / rejected updates per kind (and of refused vision fixes).
    innovations : list
        (t [s], kind, NIS [-], dof [-], accepted) when ``record_innovations``.
    """

    def __init__(self, record_innovations: bool = False):
        self.record_innovations = record_innovations
        self.events: list[tuple[float, str]] = []
        self.stats: dict[str, int] = {}
        self.innovations: list[tuple[float, str, float, int, bool]] = []

    def event(self, t_s: float, text: str) -> None:
        """Record an event.

        Parameters
        ----------
        t_s : float
            When [s].
        text : str
            What happened.
        """
        self.events.append((float(t_s), text))

    def count(self, key: str) -> None:
        """Add one to a count.

        Parameters
        ----------
        key : str
            The count's name.
        """
        self.stats[key] = self.stats.get(key, 0) + 1

    def update(self, t_s: float, kind: str, nis: float, dof: int, ok: bool) -> None:
        """Record one gated update.

        Parameters
        ----------
        t_s : float
            Time of the measurement [s].
        kind : str
            Measurement kind (``gps position``, ``baro``, ``vision``, ...).
        nis : float
            Normalised innovation squared [-].
        dof : int
            Its degrees of freedom [-].
        ok : bool
            Whether it passed the gate.
        """
        self.count(f"{kind} {'accepted' if ok else 'rejected'}")
        if self.record_innovations:
            self.innovations.append((t_s, kind, nis, dof, ok))
