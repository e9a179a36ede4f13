"""What belongs to this one paper (Actuators 2022, 11(2), 58): its printed numbers
(:mod:`~dak.paper.printed`), its data by name (:mod:`~dak.paper.data`: ``dak.paper.angles()``, ``.geometry()``,
``.validation()``), its data files recognised by content (:mod:`~dak.paper.files`), the comparisons with them (:mod:`~dak.paper.compare`), the evidence
behind each finding (:mod:`~dak.paper.evidence`) and the claims ledger (:mod:`~dak.paper.claims`).

Nothing outside this package reads ``data/paper_reported/``."""

from dak.core._lazy import attach

__getattr__, __dir__ = attach(
    __name__, {"angles": "data", "geometry": "data", "validation": "data"}, module_globals=globals()
)
