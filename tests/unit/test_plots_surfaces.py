"""plots.surfaces_figure: a response whose reduced model is the mean (no term left, as M in the
standard tillage studies) is drawn without contour lines and without matplotlib's warning."""
import warnings

import numpy as np

from paddydem import designs, plots


class _Plane:
    def __init__(self, slope):
        self.slope = slope

    def predict(self, X):
        return 10.0 + self.slope * np.asarray(X)[:, 0]


def test_a_flat_response_is_drawn_without_contour_lines(tmp_path):
    factors = [designs.Factor("a", 0.0, 1.0, "m", "A"), designs.Factor("b", 0.0, 2.0, "s", "B"),
               designs.Factor("c", 1.0, 3.0, "-", "C")]
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # "No contour levels were found" would raise
        path = plots.surfaces_figure({"PC": _Plane(2.0), "M": _Plane(0.0)}, factors,
                                     tmp_path / "s.png", title="t")
    assert path.stat().st_size > 10_000
