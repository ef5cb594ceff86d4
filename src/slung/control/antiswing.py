"""Time-delayed-feedback anti-swing (thesis section 4.3, eqs 4.42-4.43, resolved per physics.md C5).

The delayed inertial load angles shift the position reference the position controller receives:

    x_cor(t) = k_x L phiL(t - tau_x),        y_cor(t) = k_y L thetaL(t - tau_y)
    vx_cor(t) = k_x L dphiL(t - tau_x),      vy_cor(t) = k_y L dthetaL(t - tau_y)   (optional)

with a dimensionless gain k and the delay tau a fraction of T_L = 2 pi sqrt(L/g) (C5: the
thesis's "K = 0.4 L" read literally has the dimension m^2). The correction is positive: the
reference moves toward where the load was tau ago. Zero for t < tau. It composes with any
controller (thesis Figs 4.5, 4.6) because it only shapes the reference; the result keeps the
nominal reference in ``x_ref, y_ref`` and the corrections in ``x_cor, y_cor``.

The delay line is a ring buffer of the load angles and rates sampled at the control period
(the delay is rounded to whole control periods), held in the shaper's explicit state.

Two product departures in the default preset (the thesis preset has neither; docs/antiswing.md):
a first-order **washout** of the recorded angles (corner ``washout`` x omega, omega = sqrt(g/L)),
so a steady angle (wind, drag) makes no steady offset of the reference; and a **fade**: above
the amplitude sqrt(phiL^2 + thetaL^2 + (dphiL^2 + dthetaL^2) / omega^2) of ``fade[0]`` the
correction falls linearly to zero at ``fade[1]``, because at large swings the feedback pumps
the pendulum into a limit cycle (60-80 degrees) that the FLC alone does not enter.

``method = "zv" | "zvd" | "ei"`` replaces the feedback by an input shaper (control/shapers.py):
the x, y reference (position, velocity, acceleration) becomes sum_i A_i r(t - t_i), evaluated
from the route's table each step, tuned on the closed loop's swing mode (``period``, the damped
period [s], and ``damping``; by default identified from the nominal model by the simulation
layer). The shaped route is then the reference of the run (``x_ref``, ...: what the controller
flies, what tracking and the quasi-static angle are measured against); ``x_cor, y_cor`` hold
shaped - nominal. It lags the route by up to the shaper's length (``AntiSwing.delay``).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, model_validator

from slung.control.shapers import SHAPERS, impulses
from slung.layout import Layout
from slung.params import Params
from slung.plant import layout as ix
from slung.trajectory.segments import REF_AX, REF_AY, REF_VX, REF_VY, REF_X, REF_Y, evaluate_into

__all__ = [
    "METHODS",
    "PRESETS",
    "AntiSwing",
    "AntiSwingSpec",
    "hold_reference",
    "shape_input",
    "shape_reference",
]

METHODS = ("tdf", *SHAPERS)
"""tdf: the delayed feedback; zv, zvd, zvdd, ei: input shapers of the reference."""

MAX_IMPULSES = 4
"""The most impulses a shaper has (ZVDD: 4; ZVD, EI: 3)."""

# parameter layout: on, TDF gains and delays; then the method (0: TDF, 1: a shaper), the
# number of impulses, their times [s] and amplitudes
ANTISWING_PARAMS = Layout(
    "antiswing params",
    [
        ("on", 1, "-"),  # flag
        ("k_x", 1, "m/rad"),  # k_x L
        ("k_y", 1, "m/rad"),  # k_y L
        ("n_delay_x", 1, "-"),  # the delay tau_x in control periods
        ("n_delay_y", 1, "-"),
        ("velocity", 1, "-"),  # flag: also correct the velocity reference
        ("n_buf", 1, "-"),  # rows of the delay line
        ("shaper", 1, "-"),  # method: 0 TDF, 1 a shaper
        ("n_impulses", 1, "-"),
        ("t_impulses", MAX_IMPULSES, "s"),
        ("amplitudes", MAX_IMPULSES, "-"),
        ("fade_on", 1, "rad"),  # TDF: the swing amplitude from which the correction fades ...
        ("fade_off", 1, "rad"),  # ... and where it is gone (0: no fade)
        ("w2", 1, "1/s^2"),  # g / L of the nominal pendulum, for the amplitude
        ("washout", 1, "-"),  # TDF: omega_c T_s of the angles' washout (0: none)
    ],
)
A_ON, A_KX, A_KY, A_NDX, A_NDY, A_VEL, A_NBUF = ANTISWING_PARAMS.at(
    "on", "k_x", "k_y", "n_delay_x", "n_delay_y", "velocity", "n_buf"
)
A_SHAPER, A_NIMP, A_T, A_W = ANTISWING_PARAMS.at("shaper", "n_impulses", "t_impulses", "amplitudes")
A_FON, A_FOFF, A_W2, A_WASH = ANTISWING_PARAMS.at("fade_on", "fade_off", "w2", "washout")
NAP = ANTISWING_PARAMS.size
# state layout: samples written so far, then the buffer (nbuf x 4: phiL, thetaL, dphiL, dthetaL),
# from S_BUF (its length is set by the delay)
ANTISWING_STATE = Layout(
    "antiswing state",
    [("count", 1, "-"), ("phiL_lp", 1, "rad"), ("thetaL_lp", 1, "rad")],  # the washout's low-passes
)
S_COUNT, S_PHILP, S_THLP = ANTISWING_STATE.at("count", "phiL_lp", "thetaL_lp")
S_BUF = ANTISWING_STATE.size

FADE_FROM, FADE_TO = math.radians(10.0), math.radians(20.0)
"""The default preset's fade of the delayed feedback [rad] (docs/antiswing.md)."""
PRESETS = {
    "thesis": {"k": 0.4, "tau": 0.32, "velocity": False, "fade": None, "washout": 0.0},
    "default": {"k": 0.2, "tau": 0.1, "velocity": True, "fade": (FADE_FROM, FADE_TO), "washout": 0.1},
}
"""Named (k, tau / T_L, velocity correction, fade [rad], washout / omega) sets; ``default`` is
chosen in docs/antiswing.md."""


class AntiSwingSpec(BaseModel):
    """The anti-swing reference shaper of a scenario (``[antiswing]``)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    enabled: bool = Field(False, description="apply the anti-swing")
    method: Literal["tdf", "zv", "zvd", "zvdd", "ei"] = Field(
        "tdf", description="tdf: delayed feedback; zv, zvd, zvdd, ei: an input shaper of the reference"
    )
    period: float | None = Field(
        None, gt=0, description="shapers: damped period of the swing mode [s] (default: identified)"
    )
    damping: float | None = Field(
        None, ge=0, lt=1, description="shapers: damping ratio of the swing mode (default: identified)"
    )
    v_tol: float = Field(0.05, gt=0, lt=0.5, description="EI: the residual tolerated at the mode")
    preset: Literal["default", "thesis"] = Field("default", description="starting values (tdf)")
    k: float | None = Field(None, description="gain k_x = k_y, dimensionless (overrides preset)")
    k_y: float | None = Field(None, description="separate gain for y (default: k)")
    tau: float | None = Field(None, ge=0, le=5, description="delay as a fraction of T_L")
    velocity: bool | None = Field(None, description="also correct the velocity reference")
    washout: float | None = Field(
        None,
        ge=0,
        le=1,
        description=(
            "tdf: corner of a first-order washout of the delayed angles as a fraction of omega = "
            "sqrt(g / L), so a steady angle (wind, drag) makes no correction; 0: none (overrides preset)"
        ),
    )
    fade: tuple[float, float] | Literal[False] | None = Field(
        None,
        description=(
            "tdf: (from, to) [rad]: the correction falls linearly to zero as the load's amplitude "
            "sqrt(angle^2 + (rate / omega)^2) (omega = sqrt(g / L)) rises from 'from' to 'to', and "
            "is zero beyond; false: no fade (overrides preset)"
        ),
    )

    @model_validator(mode="after")
    def _check(self) -> AntiSwingSpec:
        for name in ("k", "k_y"):
            v = getattr(self, name)
            if v is not None and not -2.0 <= v <= 2.0:
                raise ValueError(f"{name} must lie in [-2, 2] (|k| >= 1 never damps, C5)")
        if (
            self.fade is not None
            and self.fade is not False
            and not 0.0 <= self.fade[0] < self.fade[1] <= math.pi / 2
        ):
            raise ValueError("fade: (from, to) with 0 <= from < to <= pi/2 [rad]")
        if self.method != "tdf":
            given = [
                n for n in ("k", "k_y", "tau", "velocity", "fade", "washout") if getattr(self, n) is not None
            ]
            if given:
                raise ValueError(
                    f"{', '.join(given)}: delayed-feedback settings, but method = '{self.method}'"
                )
        elif self.period is not None or self.damping is not None:
            raise ValueError("period, damping: shaper settings, but method = 'tdf'")
        return self

    @property
    def shaper(self) -> bool:
        """Whether this is an input shaper (needs the swing mode) rather than the feedback."""
        return self.enabled and self.method != "tdf"

    def resolved(self) -> tuple[float, float, float, bool]:
        """(k_x, k_y, tau / T_L, velocity) after applying the preset."""
        base = PRESETS[self.preset]
        k = base["k"] if self.k is None else self.k
        k_y = k if self.k_y is None else self.k_y
        tau = base["tau"] if self.tau is None else self.tau
        vel = base["velocity"] if self.velocity is None else self.velocity
        return float(k), float(k_y), float(tau), bool(vel)

    def resolved_washout(self) -> float:
        """omega_c / omega of the angles' washout after applying the preset (0: none)."""
        return float(PRESETS[self.preset]["washout"] if self.washout is None else self.washout)

    def resolved_fade(self) -> tuple[float, float] | None:
        """(from, to) [rad] of the correction's fade after applying the preset; None: no fade."""
        fade = PRESETS[self.preset]["fade"] if self.fade is None else self.fade
        return None if fade is None or fade is False else (float(fade[0]), float(fade[1]))


class AntiSwing:
    """Builds the shaper's parameter array and initial state for a control period."""

    def __init__(
        self, spec: AntiSwingSpec, nominal: Params, control_period: float,
        mode: tuple[float, float] | None = None,
    ) -> None:  # fmt: skip
        """mode: (damped period [s], damping) of the swing mode, for a shaper whose spec
        gives none (the simulation layer identifies it from the nominal model)."""
        self.spec = spec
        self.nominal = nominal
        self.control_period = control_period
        self.mode = mode

    def impulses(self) -> tuple[np.ndarray, np.ndarray]:
        """A shaper's (times [s], amplitudes)."""
        period, zeta = self.spec.period, self.spec.damping
        if period is None or zeta is None:
            if self.mode is None:
                raise ValueError(
                    f"antiswing: the {self.spec.method} shaper needs the swing mode (period, damping)"
                )
            period = period if period is not None else self.mode[0]
            zeta = zeta if zeta is not None else self.mode[1]
        return impulses(self.spec.method, period, zeta, self.spec.v_tol)

    @property
    def delay(self) -> float:
        """TDF: tau [s], rounded to whole control periods; a shaper: its length [s]."""
        if self.spec.shaper:
            return float(self.impulses()[0][-1])
        _, _, tau, _ = self.spec.resolved()
        return round(tau * self.nominal.T_L / self.control_period) * self.control_period

    def parameters(self) -> np.ndarray:
        a = np.zeros(NAP)
        if not self.spec.enabled:
            return a  # off: the kernel returns at once
        if self.spec.shaper:
            times, amps = self.impulses()
            a[A_ON] = 1.0
            a[A_SHAPER] = 1.0
            a[A_NIMP] = times.size
            a[A_T : A_T + times.size] = times
            a[A_W : A_W + amps.size] = amps
            return a
        k_x, k_y, tau, vel = self.spec.resolved()
        nd = round(tau * self.nominal.T_L / self.control_period)
        a[A_ON] = 1.0 if self.spec.enabled else 0.0
        a[A_KX] = k_x * self.nominal.L
        a[A_KY] = k_y * self.nominal.L
        a[A_NDX] = a[A_NDY] = nd
        a[A_VEL] = 1.0 if vel else 0.0
        a[A_NBUF] = nd + 1
        fade = self.spec.resolved_fade()
        if fade is not None:
            a[A_FON], a[A_FOFF] = fade
            a[A_W2] = self.nominal.g / self.nominal.L
        a[A_WASH] = (
            self.spec.resolved_washout() * math.sqrt(self.nominal.g / self.nominal.L) * self.control_period
        )
        return a

    def init(self) -> np.ndarray:
        """Empty delay line (the correction is zero until tau has passed)."""
        nbuf = int(self.parameters()[A_NBUF])  # 0 when off or a shaper
        return np.zeros(S_BUF + 4 * nbuf)


@njit(cache=True, error_model="numpy")
def shape_input(
    a: np.ndarray, table: np.ndarray, t: float, ref: np.ndarray, tmp: np.ndarray, cor: np.ndarray
) -> None:
    """An input shaper: ref's x, y channels (position, velocity, acceleration) become
    sum_i A_i r(t - t_i) of the route's table, in place; cor = (shaped - nominal) for x, y, vx, vy."""
    sx = sy = svx = svy = sax = say = 0.0
    for i in range(int(a[A_NIMP])):
        evaluate_into(table, t - a[A_T + i], tmp)  # before the route starts it is held
        w = a[A_W + i]
        sx += w * tmp[0]
        sy += w * tmp[1]
        svx += w * tmp[4]
        svy += w * tmp[5]
        sax += w * tmp[8]
        say += w * tmp[9]
    cor[0] = sx - ref[REF_X]
    cor[1] = sy - ref[REF_Y]
    cor[2] = svx - ref[REF_VX]
    cor[3] = svy - ref[REF_VY]
    ref[REF_X] = sx
    ref[REF_Y] = sy
    ref[REF_VX] = svx
    ref[REF_VY] = svy
    ref[REF_AX] = sax
    ref[REF_AY] = say


@njit(cache=True, error_model="numpy")
def hold_reference(cor: np.ndarray, ref: np.ndarray) -> None:
    """Add the delayed feedback's last correction ``cor`` to ``ref`` without recording a sample:
    the feedback holds while the cable does not carry the load (the hybrid cable)."""
    ref[REF_X] += cor[0]
    ref[REF_Y] += cor[1]
    ref[REF_VX] += cor[2]
    ref[REF_VY] += cor[3]


@njit(cache=True, error_model="numpy")
def shape_reference(a: np.ndarray, s: np.ndarray, x: np.ndarray, ref: np.ndarray, cor: np.ndarray) -> None:
    """Record the load state and add the delayed correction to ``ref`` in place (one sample).

    cor receives (x_cor, y_cor, vx_cor, vy_cor) [m, m/s]. Nothing for a shaper (``shape_input``).
    """
    if a[A_ON] == 0.0 or a[A_SHAPER] != 0.0:
        return
    nbuf = int(a[A_NBUF])
    n = int(s[S_COUNT])
    slot = S_BUF + 4 * (n % nbuf)
    # the washout and the fade below are product departures (docs/antiswing.md), not eqs 4.42-4.43
    if a[A_WASH] != 0.0:  # record the angles less their low-pass: a steady angle makes no correction
        s[S_PHILP] += a[A_WASH] * (x[ix.PHIL] - s[S_PHILP])
        s[S_THLP] += a[A_WASH] * (x[ix.THETAL] - s[S_THLP])
    s[slot] = x[ix.PHIL] - s[S_PHILP]
    s[slot + 1] = x[ix.THETAL] - s[S_THLP]
    s[slot + 2] = x[ix.DPHIL]
    s[slot + 3] = x[ix.DTHETAL]
    s[S_COUNT] = n + 1.0
    cor[0] = 0.0
    cor[1] = 0.0
    cor[2] = 0.0
    cor[3] = 0.0
    ndx = int(a[A_NDX])
    if n >= ndx:
        j = S_BUF + 4 * ((n - ndx) % nbuf)
        cor[0] = a[A_KX] * s[j]  # eq. 4.42, C5
        if a[A_VEL] != 0.0:
            cor[2] = a[A_KX] * s[j + 2]
    ndy = int(a[A_NDY])
    if n >= ndy:
        j = S_BUF + 4 * ((n - ndy) % nbuf)
        cor[1] = a[A_KY] * s[j + 1]  # eq. 4.43, C5
        if a[A_VEL] != 0.0:
            cor[3] = a[A_KY] * s[j + 3]
    if a[A_FOFF] > 0.0:  # a large swing: the correction fades out (the loop's own damping holds)
        # the amplitude of the load's excursion from the vertical (steady part included)
        amp2 = (x[ix.PHIL] ** 2 + x[ix.THETAL] ** 2) + (x[ix.DPHIL] ** 2 + x[ix.DTHETAL] ** 2) / a[A_W2]
        if amp2 > a[A_FON] * a[A_FON]:
            f = max(0.0, (a[A_FOFF] - math.sqrt(amp2)) / (a[A_FOFF] - a[A_FON]))
            cor[0] *= f
            cor[1] *= f
            cor[2] *= f
            cor[3] *= f
    ref[REF_X] += cor[0]
    ref[REF_Y] += cor[1]
    ref[REF_VX] += cor[2]
    ref[REF_VY] += cor[3]
