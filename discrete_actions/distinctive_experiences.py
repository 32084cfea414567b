"""Distinctive experiences: in which runs does an outcome occur more than by chance? (paper 2.3)

An experience is distinctive for centroid C when C labels more of its windows than C's share of
all windows (its population density) predicts: a one-sided binomial test at its own level,
``experience_alpha``. This is a *selection rule*, not an inference: it treats the windows of a
run as independent and so is liberal. The test of the next step (``actions``) stays valid
whatever rule picked the experiences, because the rule never looks at the parameters.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

# scipy.stats is imported inside the functions that use it: at module level it was two thirds
# of `import discrete_actions.pipeline` (0.95 s -> 0.37 s).
from .checks import check_alpha


@dataclass(frozen=True)
class Distinctive:
    """Binomial p-values (n_experiences, k) and the resulting selection at ``experience_alpha``."""

    p: np.ndarray
    experience_alpha: float

    @property
    def selected(self) -> np.ndarray:
        """Boolean (n_experiences, k): experience i is distinctive for centroid j."""
        return self.p < self.experience_alpha

    def best(self, centroids: Sequence[int] | np.ndarray | None = None) -> np.ndarray:
        """Per experience, its most significant distinctive centroid among ``centroids`` (all
        by default), or -1 if it has none (Figure 1's markers)."""
        cols = np.arange(self.p.shape[1]) if centroids is None else np.asarray(centroids, dtype=int)
        if cols.size == 0:
            return np.full(self.p.shape[0], -1)
        masked = np.where(self.selected[:, cols], self.p[:, cols], np.inf)
        best = cols[np.argmin(masked, axis=1)]
        return np.where(np.isfinite(masked.min(axis=1)), best, -1)


def select(n: np.ndarray, experience_alpha: float = 0.05) -> Distinctive:
    """Binomial selection over the (n_experiences, k) window-count matrix ``n``."""
    experience_alpha = check_alpha(experience_alpha, "experience_alpha")
    density = n.sum(axis=0) / n.sum()  # population density of each centroid
    per_exp = n.sum(axis=1, keepdims=True)
    # P(X >= x), X ~ Binomial(windows of the run, density): sf(x - 1).
    from scipy import stats

    p = stats.binom.sf(n - 1, per_exp, density[None, :])
    return Distinctive(p=np.clip(p, np.finfo(float).tiny, 1.0), experience_alpha=experience_alpha)
