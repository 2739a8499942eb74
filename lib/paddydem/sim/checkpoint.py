"""In-memory checkpoints of a running YADE scene and of the Python objects that observe it.

Why: an unstable tillage run (a straw pinched between a blade and the soil at 55-85 m/s, 2 of
17 runs of the heavy-straw study at the doubled step, at ~75 and ~55 % of the run) used to be
redone whole at half the time step: the failed attempts and the slower second ones cost 2,460
of that study's 13,445 core s (data/tillage/heavy_straw_study_2026-12-21/).
Going back to a checkpoint taken shortly before the blow-up and going on from there at half the
step redoes only that stretch (``unstable_rollback``, scenes/tillage.py).

What is kept:
* the scene: ``O.saveTmp`` / ``O.loadTmp`` (YADE's own serialisation of bodies, interactions,
  engines, time and step counter, in memory);
* the Python side: every observer (the tiller's shafts, the probes, the jam guard, the torque
  split, the pair fixer) has ``state()`` and ``restore(state)``. Series that only grow are kept
  as their lengths and cut back on restore, so a checkpoint costs the scene's serialisation and
  almost nothing else.
After a load, YADE's engines are new objects: ``rebind`` (a callable) points the Python
references (shaft engines, PyRunners) at the loaded ones, by label.
"""
import time


class Checkpoints:
    """The last ``depth`` checkpoints of the scene and of ``observers``.

    ``save()`` takes one (and forgets the oldest beyond ``depth``); ``restore(max_iter)`` goes
    back to the newest one taken at or before step ``max_iter`` (the oldest kept if none is),
    so that the caller can keep a margin before the step at which a blow-up was seen (a pinch
    builds up over some steps before a body is fast enough to be caught). The newer checkpoints
    are dropped; the restored one stays, so a second blow-up can go back to it again. ``cost``
    [s]: wall time spent saving and loading (measured: 0.06-0.2 s per save of a 2,000-sphere
    smoke bin, ~0.5 s in the standard scene)."""

    def __init__(self, observers, rebind=None, depth=2):
        if depth < 1:
            raise ValueError(f"checkpoint depth {depth}: must be >= 1")
        self.observers = [o for o in observers if o is not None]
        self.rebind = rebind
        self.depth = int(depth)
        self.saved = []            # oldest first: (slot, O.time, O.iter, extra, [states])
        self.cost = 0.0
        self.n_saved = 0
        self.n_restored = 0

    def save(self, extra=None):
        """Checkpoint now; ``extra``: any value of the caller's kept with it (e.g. its step
        counters), returned by :meth:`restore`."""
        from yade import O
        c0 = time.time()
        used = {s[0] for s in self.saved}
        # depth + 1 slot names: one is always free of the checkpoints kept
        slot = next(f"paddydem_checkpoint_{k}" for k in range(self.depth + 1)
                    if f"paddydem_checkpoint_{k}" not in used)
        O.saveTmp(slot)
        self.saved.append((slot, O.time, O.iter, extra, [o.state() for o in self.observers]))
        self.saved = self.saved[-self.depth:]
        self.n_saved += 1
        self.cost += time.time() - c0

    def restore(self, max_iter=None):
        """Load the newest checkpoint taken at or before step ``max_iter`` (None: the newest;
        the oldest kept if none is that early); returns its (time [s], step, extra)."""
        from yade import O
        if not self.saved:
            raise RuntimeError("no checkpoint to go back to")
        c0 = time.time()
        k = max([j for j, s in enumerate(self.saved) if max_iter is None or s[2] <= max_iter],
                default=0)
        slot, t, it, extra, states = self.saved[k]
        O.loadTmp(slot)
        for o, s in zip(self.observers, states):
            o.restore(s)
        if self.rebind is not None:
            self.rebind()
        self.saved = self.saved[:k + 1]
        self.n_restored += 1
        self.cost += time.time() - c0
        return t, it, extra


def lengths(*series):
    """The lengths of growing lists (a checkpoint of them)."""
    return tuple(len(s) for s in series)


def cut(series, n):
    """Cut each list of ``series`` back to its length in ``n`` (:func:`lengths`), in place."""
    for s, k in zip(series, n):
        del s[k:]
