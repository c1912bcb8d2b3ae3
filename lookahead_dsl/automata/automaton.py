"""The automaton: an integer-indexed, immutable, deterministic finite automaton.

States are ``0 .. n-1``.  Events are identified by their TCT label (an
integer); each carries a controllability flag and an optional name.  The
transition function is stored per state as a dict ``label -> target``, which
makes the hot loops of product and synthesis plain dict look-ups.

>>> g = Automaton.build("M", [Event(11, True), Event(10, False)], 2,
...                     [(0, 11, 1), (1, 10, 0)], initial=0, marked=[0])
>>> g.num_states, g.num_transitions, g.step(0, 11)
(2, 2, 1)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Hashable, Iterable, Iterator, Mapping, Sequence


@dataclass(frozen=True, order=True)
class Event:
    """One event: its TCT label, whether it is controllable, an optional name."""

    label: int
    controllable: bool
    name: str | None = None

    @staticmethod
    def tct(label: int, name: str | None = None) -> Event:
        """An event with TCT's default: odd labels controllable, even not."""
        return Event(label, label % 2 == 1, name)

    def __str__(self) -> str:
        return self.name if self.name is not None else str(self.label)


class Automaton:
    """A deterministic automaton over integer states ``0 .. num_states-1``.

    Attributes (read-only by convention; the object never changes once built):

    - ``name``: a display name (``""`` if none).
    - ``events``: ``dict label -> Event``, the alphabet, which may hold events
      that label no transition.
    - ``delta``: ``tuple`` of ``dict label -> target``, one per state.
    - ``initial``: the initial state, or ``None`` for the empty automaton.
    - ``marked``: ``frozenset`` of marker states.
    - ``state_labels``: ``tuple`` of hashable per-state labels (a cell number,
      a tuple of component states, ...) or ``None``.  Exporters use them.
    """

    __slots__ = ("name", "events", "delta", "initial", "marked", "state_labels")

    def __init__(
        self,
        name: str,
        events: Mapping[int, Event],
        delta: Sequence[Mapping[int, int]],
        initial: int | None,
        marked: Iterable[int],
        state_labels: Sequence[Hashable] | None = None,
    ) -> None:
        self.name = name
        self.events = dict(events)
        self.delta: tuple[dict[int, int], ...] = tuple(d if type(d) is dict else dict(d) for d in delta)
        self.initial = initial
        self.marked = frozenset(marked)
        self.state_labels = tuple(state_labels) if state_labels is not None else None

    # -- construction ---------------------------------------------------------

    @classmethod
    def build(
        cls,
        name: str,
        events: Iterable[Event],
        num_states: int,
        transitions: Iterable[tuple[int, int, int]],
        initial: int | None = 0,
        marked: Iterable[int] = (),
        state_labels: Sequence[Hashable] | None = None,
    ) -> Automaton:
        """Build from ``(source, label, target)`` triples.

        Raises ``ValueError`` on nondeterminism, an unknown event or a state
        out of range (in a transition, ``initial`` or ``marked``).

        >>> Automaton.build("M", [], 2, [], initial=2)
        Traceback (most recent call last):
        ...
        ValueError: initial state 2: state out of range (states are 0 to 1)
        """
        if num_states and initial is not None and not 0 <= initial < num_states:
            raise ValueError(f"initial state {initial}: {_out_of_range(num_states)}")
        marked = list(marked)
        bad = next((m for m in marked if not 0 <= m < num_states), None)
        if bad is not None:
            raise ValueError(f"marked state {bad}: {_out_of_range(num_states)}")
        evs = {e.label: e for e in events}
        delta: list[dict[int, int]] = [{} for _ in range(num_states)]
        for src, label, dst in transitions:
            if label not in evs:
                raise ValueError(f"transition ({src}, {label}, {dst}): unknown event {label}")
            if not (0 <= src < num_states and 0 <= dst < num_states):
                raise ValueError(f"transition ({src}, {label}, {dst}): state out of range")
            old = delta[src].get(label)
            if old is not None and old != dst:
                raise ValueError(f"nondeterministic: state {src} has event {label} to {old} and {dst}")
            delta[src][label] = dst
        return cls(name, evs, delta, initial if num_states else None, marked, state_labels)

    @classmethod
    def from_labelled(
        cls,
        name: str,
        events: Iterable[Event],
        initial: Hashable,
        transitions: Iterable[tuple[Hashable, int, Hashable]],
        marked: Iterable[Hashable] = (),
        states: Iterable[Hashable] = (),
    ) -> Automaton:
        """Build from transitions between arbitrary hashable state labels.

        State numbers follow first appearance: the initial state, then
        ``states`` in order, then the transitions in order, so the result is
        deterministic for a deterministic input order.
        """
        index: dict[Hashable, int] = {}
        labels: list[Hashable] = []

        def num(s: Hashable) -> int:
            i = index.get(s)
            if i is None:
                i = index[s] = len(labels)
                labels.append(s)
            return i

        num(initial)
        for s in states:
            num(s)
        triples = [(num(a), e, num(b)) for a, e, b in transitions]
        marks = [num(m) for m in marked]
        return cls.build(name, events, len(labels), triples, 0, marks, labels)

    # -- queries --------------------------------------------------------------

    @property
    def num_states(self) -> int:
        return len(self.delta)

    @property
    def num_transitions(self) -> int:
        return sum(len(d) for d in self.delta)

    @property
    def controllable(self) -> frozenset[int]:
        return frozenset(l for l, e in self.events.items() if e.controllable)

    @property
    def uncontrollable(self) -> frozenset[int]:
        return frozenset(l for l, e in self.events.items() if not e.controllable)

    def step(self, state: int, label: int) -> int | None:
        return self.delta[state].get(label)

    def transitions(self) -> Iterator[tuple[int, int, int]]:
        """All ``(source, label, target)`` triples, sorted by source then label."""
        for src, d in enumerate(self.delta):
            for label in sorted(d):
                yield src, label, d[label]

    def label_of(self, state: int) -> Hashable:
        """The state's label if it has one, else its number."""
        return self.state_labels[state] if self.state_labels is not None else state

    def renamed(self, name: str) -> Automaton:
        return Automaton(name, self.events, self.delta, self.initial, self.marked, self.state_labels)

    def is_empty(self) -> bool:
        return self.initial is None or self.num_states == 0

    def __repr__(self) -> str:
        return (
            f"Automaton({self.name!r}, states={self.num_states}, "
            f"transitions={self.num_transitions}, marked={len(self.marked)})"
        )

    @staticmethod
    def empty(name: str, events: Mapping[int, Event]) -> Automaton:
        """The automaton with no states (TCT's EMPTY), over the given alphabet."""
        return Automaton(name, events, (), None, ())


def _out_of_range(num_states: int) -> str:
    return f"state out of range (states are 0 to {num_states - 1})" if num_states else "state out of range (no states)"
