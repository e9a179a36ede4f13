"""A gripper of identical DAK fingers: opening level, the pressure for an opening, object size.

The paper's purpose (Sections 1 and 5) is a sensorless soft gripper that knows its opening
from the pressure it applies. All fingers share one DAK model and one pressure, so one
finger shape is computed per pressure and placed at each finger's mount.

Frames. The gripper frame has x across the gripper and y along its axis (up, away from the
object). A finger's own frame is the DAK model's frame shifted to A0: u along the unbent
finger, v towards the side it bends to. A finger is mounted at ``base_mm`` (where its A0 sits),
its u axis pointing at ``axis_deg`` from the gripper's x axis, and it bends to the left of
that axis (``bend=+1``, counter-clockwise) or to the right (``bend=-1``).

Gripping surface. The mechanism's links run along the strain-limiting layer, which carries the
gripping pads (Section 4.2, Figure 4). ``pad_thickness_mm`` offsets the surface from the links
towards the bending side, for pads that stand proud of that layer (0 by default: the paper
gives no pad thickness).

Openings. The **fingertip gap** is the distance between the tips of the two fingers of
``tip_pair`` (fingers 0 and 1 by default; the ends of their last links, on the gripping surface).
The **narrowest gap** is the smallest distance between the gripping surfaces of any two fingers
(0 where they touch or cross). The DAK model describes free bending, so both hold up to the
moment of contact (Section 5).

One module per job: :mod:`~dak.gripper.mount` (fingers and pads), :mod:`~dak.gripper.surfaces`
(distances between surfaces), :mod:`~dak.gripper.gripper` (the :class:`Gripper`),
:mod:`~dak.gripper.inverse` (pressure for a width), :mod:`~dak.gripper.uncertainty` (the opening's
band and the safe pressure) and :mod:`~dak.gripper.planning` (tables and the grasp plan).
"""

from dak.core.exceptions import OpeningError
from dak.gripper.gripper import Gripper, ObjectSize, ReportGripper, report_gripper
from dak.gripper.mount import DEFAULT_BASE_GAP_MM, Finger, opposed_pair
from dak.gripper.surfaces import Opening, OpeningBand

__all__ = [
    "DEFAULT_BASE_GAP_MM",
    "Finger",
    "Gripper",
    "ObjectSize",
    "Opening",
    "OpeningBand",
    "OpeningError",
    "ReportGripper",
    "opposed_pair",
    "report_gripper",
]

from dak.core._lazy import attach  # noqa: E402 - after the names it lists

__getattr__, __dir__ = attach(__name__, module_globals=globals())  # every submodule, on first access
