"""Model choices of the transport discretisation."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..laws.regularisation import DEFAULT_SMOOTHING, DEFAULT_STORAGE

__all__ = ["TransportOptions", "IDA_SHARPEST_SMOOTHING"]

#: The sharpest rounding of the saturation kink (``kink_smoothing``) that IDA is run
#: with. Below it each node's crossing of full saturation holds IDA's error test on its
#: pore liquid deficit to steps ~atol/(filling rate), and where many nodes fill in quick
#: succession IDA crawls: the plain MondiCF immersion (DW, to 10 s, defaults) is refused
#: by the stall detector on 200, 400 and 800 nodes at 0, and on 400 nodes at 0.002 (near
#: the face, at 69 µs), while 0.003 … 0.03 run it and the coated immersion and the curl
#: tests on 200–800 nodes (benchmarks/sharp_rounding.py, docs/regularisation.md).
IDA_SHARPEST_SMOOTHING = 0.003


@dataclass(frozen=True)
class TransportOptions:
    """Model choices of the transport discretisation.

    Parameters
    ----------
    exchange : {"consistent", "weak_form"}
        Reading of the pore–fiber exchange (the thesis' strong and weak forms
        disagree). ``"consistent"``: Γ is the
        uptake rate per fiber volume, ``φ_f dS_f/dt = Γ`` (eq. 2.4b with 2.3 and
        2.14–2.20). ``"weak_form"``: the thesis' discretised eq. 3.4b,
        ``φ_f (1 − φ_p) dS_f/dt = Γ`` (fibers fill 1/(1 − φ_p) times faster).
        Both conserve liquid.
    saturated_storage : float
        Pseudo-compressibility ε of the saturated zone (see
        :class:`~mol_paper.laws.regularisation.RegularisedLaw`) [-]. The pores hold
        at most a fraction ~ε more liquid than their volume. A law flatter at
        saturation than that (pressure length p_c |dS_p/dp_c| < ε at its air entry:
        van Genuchten without one) has its saturated zone begin inside the law, where
        its pressure length reaches ε; ``kink_smoothing`` then shapes only the
        coordinate u, not the law (docs/decisions.md).
    kink_smoothing : float
        Length w of the exponential rounding of S_p(u) at full saturation [-]
        (the storage dS_p/du decays from 1 to ε as e^{−(u − 1 + w)/w}; see
        :class:`~mol_paper.laws.regularisation.RegularisedLaw`), scaled down for a law
        whose pressure falls steeply at saturation
        (:attr:`~mol_paper.laws.regularisation.RegularisedLaw.rounding`); 0 = none.
        :func:`~mol_paper.simulate` with IDA refuses values below
        :data:`IDA_SHARPEST_SMOOTHING` (0.003): with a sharper kink IDA crawls where
        many nodes fill at once (docs/regularisation.md); backward Euler takes any.
        Measured against the regularisation-free limit (200 nodes): at the default
        0.03 every quantity of every law within 0.06 %; at the former 0.1 the coated
        penetration time moved −0.56 % and the plain time to 50 % pore saturation
        +0.19 %, with 1/1.36 (plain) and 1/1.17 (coated) of the steps
        (docs/regularisation.md).
    fiber_floor : float
        s₀ of :func:`~mol_paper.laws.fibers.fiber_state`: the fiber inflow's 1/S_f
        singularity (eq. 2.18) is capped at 1/s₀ and S_f is the unknown. 0 integrates
        m = S_f² instead, which is exact but couples to the pores through √m (not
        Lipschitz at 0), and then IDA needs ~5× more steps at tight tolerances and
        its error estimate can be fooled. Measured on plain MondiCF/DW: s₀ = 1e-4
        moves the times to 50 %/95 % fiber saturation by 0.05 %/0.07 % from the
        exact limit, s₀ = 1e-5 by 0.02 %/0.06 %.
    """

    exchange: Literal["consistent", "weak_form"] = "consistent"
    saturated_storage: float = DEFAULT_STORAGE
    kink_smoothing: float = DEFAULT_SMOOTHING
    fiber_floor: float = 1e-4

    def __post_init__(self) -> None:
        if self.exchange not in ("consistent", "weak_form"):
            raise ValueError(f"TransportOptions.exchange = {self.exchange!r} must be "
                             "'consistent' or 'weak_form'")
        if not 0.0 < self.saturated_storage <= 0.1:
            raise ValueError(f"TransportOptions.saturated_storage = {self.saturated_storage!r} "
                             "is outside the allowed range (0, 0.1]")
        if not 0.0 <= self.fiber_floor <= 0.1:
            raise ValueError(f"TransportOptions.fiber_floor = {self.fiber_floor!r} "
                             "is outside the allowed range [0, 0.1]")
        if not 0.0 <= self.kink_smoothing <= 0.2:
            raise ValueError(f"TransportOptions.kink_smoothing = {self.kink_smoothing!r} "
                             "is outside the allowed range [0, 0.2]")
