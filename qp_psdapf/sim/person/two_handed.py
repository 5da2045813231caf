"""A person with two hands: one person's head, face and hand, and another's hand."""

from __future__ import annotations

from .sample import Person, PersonSample


class TwoHandedPerson(Person):
    """Two hands at once: ``primary``'s person, and ``second``'s hand as the second hand.

    Args:
        primary: The person (head, face, first hand and forearm).
        second: A person whose hand is the second hand (the rest of it is ignored).
    """

    def __init__(self, primary: Person, second: Person) -> None:
        self.primary = primary
        self.second = second
        self.duration = max(primary.duration, second.duration)

    def sample(self, t: float) -> PersonSample:
        """The primary's sample at ``t`` [s], with the second's hand as ``second_hand``."""
        return self.primary.sample(t)._replace(second_hand=self.second.sample(t).hand)


__all__ = ["TwoHandedPerson"]
