"""The cut-off that Brooks–Corey and van Genuchten share (thesis appendices C, D).

Both laws are positive for every p_c, so a dry state needs a cut-off:

* **dry end**: a residual saturation s_c (``cutoff_saturation``, default
  :data:`DEFAULT_CUTOFF`). The law used is ``S = (S_e(p_c) − s_c)/(1 − s_c)``, which
  is exactly 0 at ``pc_max = S_e⁻¹(s_c)`` and differs from S_e by < s_c everywhere; its
  permeability is ``K_sat (K_r(S_e) − K_r(s_c))/(1 − K_r(s_c))`` (0 at pc_max, K_sat at
  S = 1). This mirrors the linear law, which also ends with a finite slope at its
  pc_max, and makes the dry initial state representable.
* **wet end**: each law's own (Brooks–Corey's bubbling pressure, van Genuchten's
  air-entry pressure; see their modules).

K_sat is that of the linear model of the same medium (eq. D.12), as in the thesis.
"""

from __future__ import annotations

from functools import partial

import numpy as np
from numpy.typing import ArrayLike

from ..problem.validation import check_range as _check_range
from .regularisation import GenericPressureInU

__all__ = ["DEFAULT_CUTOFF", "CutOffLaw", "check_open"]

DEFAULT_CUTOFF = 1e-6   #: residual saturation s_c at which the BC/VG laws are cut off [-]

#: ValueError naming the field unless low < value ≤ high (the parameters' own check)
check_open = partial(_check_range, low_open=True)


class CutOffLaw:
    """What Brooks–Corey and van Genuchten share: the cut-off at s_c (the module notes).

    Needs ``pc_min``, ``pc_max``, ``cutoff``, ``k_sat``, ``_kr_cut`` = K_r(s_c), and the
    law's ``effective_saturation(p_c)``, ``relative_permeability(S_e)`` and
    ``relative_permeability_derivative(S_e)``.
    """

    def saturation(self, p_c: ArrayLike) -> np.ndarray:
        """S(p_c) = (S_e − s_c)/(1 − s_c) [-]: 1 below pc_min, 0 above pc_max."""
        p = np.asarray(p_c, dtype=float)
        s = (self.effective_saturation(p) - self.cutoff) / (1.0 - self.cutoff)
        return np.where(p <= self.pc_min, 1.0, np.where(p >= self.pc_max, 0.0, s))

    def permeability(self, saturation: ArrayLike) -> np.ndarray:
        """K_p(S) = K_sat (K_r(S_e) − K_r(s_c))/(1 − K_r(s_c)) [m²], S clipped to [0, 1]."""
        se = self.cutoff + (1.0 - self.cutoff) * np.clip(saturation, 0.0, 1.0)
        return self.k_sat * (self.relative_permeability(se) - self._kr_cut) / (1.0 - self._kr_cut)

    def permeability_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dK_p/dS [m²] (0 outside [0, 1])."""
        s = np.asarray(saturation, dtype=float)
        se = self.cutoff + (1.0 - self.cutoff) * np.clip(s, 0.0, 1.0)
        d = (self.k_sat * (1.0 - self.cutoff) / (1.0 - self._kr_cut)
             * self.relative_permeability_derivative(se))
        return np.where((s < 0.0) | (s > 1.0), 0.0, d)

    def pressure_in_u(self) -> GenericPressureInU:
        """p_c(u) in the generalised saturation (:class:`GenericPressureInU`)."""
        return GenericPressureInU(self)
