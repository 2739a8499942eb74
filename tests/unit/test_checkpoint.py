"""sim.checkpoint.Checkpoints' bookkeeping, on a stand-in for YADE's Omega (the scene test
test_a_blow_up_goes_back_to_a_checkpoint_and_on_at_half_the_step runs it in a real scene)."""
import sys
import types

import pytest


class FakeOmega:
    """What Checkpoints uses of yade.O: time, iter, saveTmp and loadTmp (a dict of slots)."""

    def __init__(self):
        self.time, self.iter, self.slots = 0.0, 0, {}

    def saveTmp(self, slot):
        self.slots[slot] = (self.time, self.iter)

    def loadTmp(self, slot):
        self.time, self.iter = self.slots[slot]


class Series:
    """An observer: a growing list, kept as its length."""

    def __init__(self):
        self.values = []

    def state(self):
        from paddydem.sim import checkpoint
        return checkpoint.lengths(self.values)

    def restore(self, state):
        from paddydem.sim import checkpoint
        checkpoint.cut([self.values], state)


@pytest.fixture
def omega(monkeypatch):
    O = FakeOmega()
    monkeypatch.setitem(sys.modules, "yade", types.SimpleNamespace(O=O))
    return O


def step(O, series, n=100):
    for _ in range(n):
        O.iter += 1
        O.time += 1e-4
        series.values.append(O.iter)


def test_restore_goes_to_the_newest_checkpoint_before_the_margin_and_drops_later_ones(omega):
    from paddydem.sim.checkpoint import Checkpoints
    s, rebound = Series(), []
    ck = Checkpoints([s, None], rebind=lambda: rebound.append(omega.iter), depth=2)
    for k in range(5):                      # checkpoints at steps 0, 100, ..., 400
        ck.save(extra=k)
        step(omega, s)
    assert [c[2] for c in ck.saved] == [300, 400] and ck.n_saved == 5
    # the slots of the two kept checkpoints are different, and a third name is free
    assert len({c[0] for c in ck.saved}) == 2
    t, it, extra = ck.restore(max_iter=350)         # 400 is too late: 300
    assert (it, extra) == (300, 3) and omega.iter == 300 and t == pytest.approx(0.03)
    assert s.values == list(range(1, 301)) and rebound == [300]
    assert [c[2] for c in ck.saved] == [300]        # the newer one is gone, this one stays
    step(omega, s)
    ck.save(extra="after")                          # must not overwrite the one at 300
    step(omega, s)
    assert ck.restore(max_iter=0)[1] == 300         # none that early: the oldest kept
    assert omega.iter == 300 and len(s.values) == 300 and ck.n_restored == 2


def test_restore_without_a_checkpoint_or_depth_zero_is_an_error(omega):
    from paddydem.sim.checkpoint import Checkpoints
    with pytest.raises(ValueError, match="depth 0"):
        Checkpoints([], depth=0)
    with pytest.raises(RuntimeError, match="no checkpoint"):
        Checkpoints([]).restore()
