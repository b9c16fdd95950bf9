"""The memory pairs a 5.7 experiment runs on: a folder of ``sim_memory offsets`` or one imported pair.

* ``offsets=DIR``: the folder ``rosrun rosstuhl_sim sim_memory offsets DIR``
  wrote: ``DIR/route`` is the memory, every ``DIR/left<m>``, ``DIR/right<m>``
  (views at m metres beside the route, REP 103: left > 0) and
  ``DIR/route-<sky>`` (a repeat) is the current views of one pair, named
  by its folder.  Ground truth: the nearest route snapshot in the plane
  (``odometry.csv`` holds the simulator's true poses), which is the same
  station beside the route and stays right where views were left out.
* ``memory=M, current=C``: one pair, e.g. an imported real teach and
  repeat (``rosrun rosstuhl_nav memory unpack BAG`` or ``memory export``),
  or a panorama dataset without ``camera.yaml``; ground truth ``odometry``,
  ``gps``, ``same-index``, ``ends`` (the first and the last views
  correspond, the rest interpolated by travel distance, or by index without
  odometry: 5.1's key correspondences) or a ground truth file
  (omnicam.evaluation.ground_truth_file).

Every problem is a one-line :class:`omnicam.errors.UserError` naming the folder.
"""

import dataclasses
import os
import re

from omnicam.errors import UserError
from omnicam.evaluation.memories import Memory

__all__ = ["PairInput", "offsets_pairs", "memory_pair", "GROUND_TRUTH_CHOICES"]

GROUND_TRUTH_CHOICES = ("odometry", "gps", "same-index", "ends")
_BESIDE = re.compile(r"^(left|right)(\d+(?:\.\d+)?)$")
_REPEAT = re.compile(r"^route-[A-Za-z0-9_.+-]+$")


@dataclasses.dataclass
class PairInput:
    """One memory pair of an experiment: folders, ground truth spec (experiment YAML form), offset [m] if known."""

    name: str
    memory: str
    current: str
    ground_truth: dict
    offset: object = None        # REP 103 lateral offset of the current views [m], None: not beside the route

    def as_yaml(self, **extra):
        d = dict(name=self.name, memory=self.memory, current=self.current, ground_truth=self.ground_truth)
        d.update({k: v for k, v in extra.items() if v})
        return d


def _offset_of(name):
    m = _BESIDE.match(name)
    if not m:
        return None
    return float(m.group(2)) * (1 if m.group(1) == "left" else -1)


def offsets_pairs(folder, names=None):
    """The pairs of a ``sim_memory offsets`` folder, right (most negative) to left, then repeats.

    `names`: keep only these pairs (folder names), in this order.
    """
    folder = os.path.abspath(folder)
    if not os.path.isdir(folder):
        raise UserError(f"{folder}: no such folder (give the output folder of `sim_memory offsets`)")
    route = os.path.join(folder, "route")
    if not os.path.isdir(route):
        raise UserError(f"{folder}: no route/ memory folder in it (not a folder of `sim_memory offsets`?)")
    Memory(route)                              # a route without snapshots is one line naming it
    found = sorted(n for n in os.listdir(folder) if os.path.isdir(os.path.join(folder, n))
                   and (_BESIDE.match(n) or _REPEAT.match(n)))
    found.sort(key=lambda n: (_offset_of(n) is None, _offset_of(n) or 0.0, n))
    if names:
        missing = [n for n in names if n not in found]
        if missing:
            raise UserError(f"{folder}: no memory {missing[0]!r} beside route/ (there are: {', '.join(found)})")
        found = list(names)
    if not found:
        raise UserError(f"{folder}: route/ has no memory beside it (left<m>/, right<m>/ or route-<sky>/)")
    pairs = []
    for n in found:
        Memory(os.path.join(folder, n))
        pairs.append(PairInput(n, route, os.path.join(folder, n), {"positions": "odometry"}, _offset_of(n)))
    return pairs


def memory_pair(memory, current, ground_truth="ends", name=None):
    """One pair of two memory folders; `ground_truth` one of :data:`GROUND_TRUTH_CHOICES` or a file."""
    mem, cur = Memory(memory), Memory(current)
    if ground_truth == "odometry" or ground_truth == "gps":
        spec = {"positions": ground_truth}
    elif ground_truth == "same-index":
        if len(mem) != len(cur):
            raise UserError(f"{cur.source}: {len(cur)} views but the memory {mem.source} has {len(mem)}; "
                            "same-index ground truth needs one view per snapshot")
        spec = {"same_index": True}
    elif ground_truth == "ends":
        spec = {"keys": [[0, 0], [len(cur) - 1, len(mem) - 1]]}
    elif os.path.isfile(ground_truth):
        spec = {"file": os.path.abspath(ground_truth)}
    else:
        raise UserError(f"{ground_truth}: no such ground truth file (or give one of {', '.join(GROUND_TRUTH_CHOICES)})")
    if name is None:
        name = re.sub(r"[^A-Za-z0-9_.+@-]", "_", os.path.basename(cur.source.rstrip(os.sep)) or "pair")
    return [PairInput(name, mem.source, cur.source, spec)]
