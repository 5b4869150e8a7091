"""Stability reports of linearized closed loops: modes, damping, dominant states, verdict, plot."""

from __future__ import annotations

import dataclasses as dc
import pathlib

import numpy as np

#: Eigenvalues with |λ| below this (continuous, [1/s]) are structural zeros: a continuum of
#: equilibria (e.g. null-space directions without stiffness), reported by name, not counted.
STRUCTURAL_ZERO_TOL = 1e-6
#: A continuous mode is unstable when Re λ exceeds this [1/s] (numerical noise floor).
UNSTABLE_TOL = 1e-6
#: When the model predicts k structural zeros (``expected_zeros``) but fewer eigenvalues are
#: below STRUCTURAL_ZERO_TOL (finite-difference noise, weak couplings), the remaining ones are
#: taken from the modes with |λ| below this [1/s], smallest first.
NEAR_ZERO_TOL = 1e-2
#: A decaying oscillatory mode with a damping ratio below this is *lightly damped*: stable, but
#: on a robot it rings after every disturbance (ζ = 0.05: an overshoot of 85 % per half cycle,
#: about 3 cycles to decay by e). Flagged as a warning in the verdict, analysis.json, the pole
#: plot and ``compare --analyze``; ``damping_threshold`` changes it.
DAMPING_WARNING_ZETA = 0.05


@dc.dataclass
class Mode:
    """One eigen-mode: λ, natural frequency ω_n = |λ| [rad/s], damping ratio ζ = −Re λ/|λ|, and
    the names of the states with the largest entries of its (normalized) eigenvector."""

    eigenvalue: complex
    natural_frequency: float
    damping_ratio: float
    dominant_states: list

    def as_dict(self):
        re = self.eigenvalue.real
        return {
            "eigenvalue": [re, self.eigenvalue.imag],
            "natural_frequency_rad_s": self.natural_frequency,
            "frequency_hz": abs(self.eigenvalue.imag) / (2.0 * np.pi),
            "damping_ratio": self.damping_ratio,
            "time_constant_s": -1.0 / re if re < 0.0 else None,
            "dominant_states": self.dominant_states,
        }


@dc.dataclass
class StabilityReport:
    """Verdict of a linear model.

    Attributes:
        stable: every non-structural mode decays (continuous: Re λ < 0; sampled: |λ| < 1).
        max_real_part: spectral abscissa of the non-structural modes [1/s] (sampled: of the
            equivalent continuous eigenvalues log(λ)/T).
        spectral_radius: max |λ| (sampled models), else None.
        modes: all modes, slowest first. structural_zeros: the excluded ones.
        slowest, fastest: the slowest and fastest non-structural modes.
        offending: the modes that do not decay (neutral ones included).
        neutral: predicted near-zero modes beyond the exact structural zeros (see
            :func:`stability_report`); stable_excluding_neutral: the verdict without them.
        damping_threshold: ζ below which a decaying oscillatory mode is lightly damped.
        lightly_damped: those modes (one per conjugate pair), least damped first.
        min_damping_ratio: the smallest ζ of the decaying non-structural modes (None if none).
    """

    stable: bool
    max_real_part: float
    spectral_radius: float | None
    modes: list
    structural_zeros: list
    slowest: Mode | None
    fastest: Mode | None
    offending: list
    neutral: list = dc.field(default_factory=list)
    stable_excluding_neutral: bool = True
    damping_threshold: float = DAMPING_WARNING_ZETA
    lightly_damped: list = dc.field(default_factory=list)
    min_damping_ratio: float | None = None

    @property
    def warnings(self) -> list[str]:
        """One line per lightly damped mode."""
        return [
            f"lightly damped mode: λ = {m.eigenvalue:.4g} ({_hz(m):.3g} Hz, ζ = "
            f"{m.damping_ratio:.3g} < {self.damping_threshold:g}, decays by e in "
            f"{-1.0 / m.eigenvalue.real:.3g} s), dominated by {', '.join(m.dominant_states[:3])}"
            for m in self.lightly_damped
        ]

    def damping_report(self) -> list[dict]:
        """Every mode that is not a structural zero, one per conjugate pair, least damped first:
        λ, ω, f, ζ, time constant and dominant states (``lightly_damped`` flags ζ below the
        threshold)."""
        zeros = {id(m) for m in self.structural_zeros}
        rows = []
        for m in sorted(self.modes, key=lambda m: m.damping_ratio):
            if id(m) in zeros or m.eigenvalue.imag < 0.0:
                continue
            row = m.as_dict()
            row["lightly_damped"] = any(m is x for x in self.lightly_damped)
            rows.append(row)
        return rows

    def as_dict(self) -> dict:
        return {
            "min_damping_ratio": self.min_damping_ratio,
            "damping_threshold": self.damping_threshold,
            "lightly_damped_modes": [m.as_dict() for m in self.lightly_damped],
            "warnings": self.warnings,
            "damping_report": self.damping_report(),
            "stable": self.stable,
            "max_real_part": self.max_real_part if np.isfinite(self.max_real_part) else None,
            "spectral_radius": self.spectral_radius,
            "eigenvalues": [[m.eigenvalue.real, m.eigenvalue.imag] for m in self.modes],
            "structural_zeros": [m.as_dict() for m in self.structural_zeros],
            "slowest_mode": self.slowest.as_dict() if self.slowest else None,
            "fastest_mode": self.fastest.as_dict() if self.fastest else None,
            "offending_modes": [m.as_dict() for m in self.offending],
            "neutral_modes": [m.as_dict() for m in self.neutral],
            "stable_excluding_neutral": self.stable_excluding_neutral,
        }

    def verdict(self) -> str:
        zeros = f"{len(self.structural_zeros)} structural zero(s) excluded"
        if self.neutral:
            zeros += (
                f", {len(self.neutral)} predicted neutral mode(s) with Re(λ) = "
                + ", ".join(f"{m.eigenvalue.real:+.2g}" for m in self.neutral)
                + " 1/s"
            )
        re = (
            f"{self.max_real_part:.4g} 1/s"
            if np.isfinite(self.max_real_part)
            else "- (no other mode)"
        )
        if self.stable:
            text = f"STABLE: max Re(λ) = {re}; slowest mode {_fmt(self.slowest)}; {zeros}"
            if self.lightly_damped:
                m = self.lightly_damped[0]
                text += (
                    f"; WARNING: {len(self.lightly_damped)} lightly damped mode(s) (ζ < "
                    f"{self.damping_threshold:g}), least damped ζ = {m.damping_ratio:.3g} at "
                    f"{_hz(m):.3g} Hz"
                )
            return text
        if self.stable_excluding_neutral:
            return (
                f"UNSTABLE only along the predicted neutral direction(s) ({zeros}); "
                f"every other mode decays: max Re(λ) = {re}, slowest {_fmt(self.slowest)}"
            )
        worst = self.offending[0]
        return (
            f"UNSTABLE: {len(self.offending)} growing mode(s); worst λ = {worst.eigenvalue:.4g} "
            f"dominated by {', '.join(worst.dominant_states)}"
        )


def _hz(mode) -> float:
    """The damped frequency |Im λ| / 2π [Hz]."""
    return abs(mode.eigenvalue.imag) / (2.0 * np.pi)


def _fmt(mode):
    if mode is None:
        return "-"
    states = ", ".join(mode.dominant_states[:2])
    return f"λ = {mode.eigenvalue:.4g} (ζ = {mode.damping_ratio:.3g}, {states})"


def stability_report(
    model,
    *,
    dominant: int = 3,
    structural_tol: float = STRUCTURAL_ZERO_TOL,
    unstable_tol: float = UNSTABLE_TOL,
    expected_zeros: int = 0,
    damping_threshold: float = DAMPING_WARNING_ZETA,
) -> StabilityReport:
    """Eigen-analysis of a :class:`~drake_coop.analysis.linearize.LinearModel`.

    Structural zeros — neutral directions of a continuum of equilibria — are the eigenvalues
    with |λ| < ``structural_tol`` (sampled models: |λ − 1| < T·tol) *provided* their number equals
    the nullity of A (resp. Φ − I): a larger cluster is a Jordan block (a double integrator
    grows like t) and counts as unstable. They are listed by dominant state and excluded from
    the verdict. ``expected_zeros``: how many the model's structure predicts; when fewer are
    found, the next near-zero modes (|λ| < NEAR_ZERO_TOL) are reported as *neutral* modes — kept
    in the verdict (a neutral mode with Re λ > ``unstable_tol`` makes the loop unstable) and
    listed separately, so the verdict of the other modes stays visible
    (``stable_excluding_neutral``). Decaying oscillatory modes with ζ < ``damping_threshold``
    are *lightly damped*: listed (one per conjugate pair) and warned about in the verdict.

    Raises:
        NonFiniteError: A contains NaN or infinity.
    """
    from drake_coop.errors import NonFiniteError

    A = np.asarray(model.A, float)
    if not np.isfinite(A).all():
        raise NonFiniteError("A: the linear model contains non-finite entries")
    w, V = np.linalg.eig(A)
    names = list(model.state_names)
    n = A.shape[0]
    ref = np.eye(n) if model.discrete else np.zeros((n, n))
    scale = structural_tol * (model.period if model.discrete else 1.0)
    nullity = n - np.linalg.matrix_rank(A - ref, tol=max(scale, 1e-12 * max(1.0, np.abs(A).max())))
    modes: list[Mode] = []
    zeros: list[Mode] = []
    for k in range(w.size):
        lam = complex(w[k])
        # discrete → equivalent continuous eigenvalue log(λ)/T (λ = 0, a deadbeat mode: very fast)
        lam_c = (
            np.log(lam if abs(lam) > 1e-300 else 1e-300) / model.period if model.discrete else lam
        )
        v = np.abs(V[:, k])
        v = v / max(v.max(), 1e-300)
        top = [names[i] for i in np.argsort(-v)[:dominant]]
        wn = abs(lam_c)
        zeta = -lam_c.real / wn if wn > 0 else 1.0
        mode = Mode(complex(lam_c), float(wn), float(zeta), top)
        is_zero = abs(lam - 1.0) < scale if model.discrete else abs(lam) < scale
        (zeros if is_zero else modes).append(mode)
    defective = []
    if len(zeros) > nullity:  # a Jordan block: not a continuum of equilibria
        for m in zeros:
            m.dominant_states = m.dominant_states + ["(defective zero: grows like t)"]
        defective, zeros = zeros, []
    modes.sort(key=lambda m: m.natural_frequency)
    # Predicted near-zero modes are taken from the ordinary modes only: a defective zero is
    # never excused as "neutral" (it grows like t whatever the model predicts).
    neutral: list[Mode] = []
    while (
        len(zeros) + len(neutral) < expected_zeros
        and modes
        and modes[0].natural_frequency < NEAR_ZERO_TOL
    ):
        neutral.append(modes.pop(0))
    active = list(modes)
    growing = [m for m in active if m.eigenvalue.real > unstable_tol] + defective
    growing_neutral = [m for m in neutral if m.eigenvalue.real > unstable_tol]
    offending = sorted(growing + growing_neutral, key=lambda m: -m.eigenvalue.real)
    max_re = max((m.eigenvalue.real for m in active + defective), default=float("-inf"))
    decaying = [m for m in active if m.eigenvalue.real <= unstable_tol]
    slowest = min(decaying, key=lambda m: -m.eigenvalue.real, default=None)
    fastest = max(active + defective, key=lambda m: m.natural_frequency, default=None)
    radius = float(np.max(np.abs(w))) if model.discrete else None
    # one per conjugate pair (Im λ ≥ 0), the decaying non-structural modes
    damped = [m for m in decaying if m.eigenvalue.imag >= 0.0 and m.eigenvalue.real < 0.0]
    light = sorted(
        (m for m in damped if m.damping_ratio < damping_threshold and m.eigenvalue.imag > 0.0),
        key=lambda m: m.damping_ratio,
    )
    min_zeta = min((m.damping_ratio for m in damped), default=None)
    return StabilityReport(
        stable=not offending,
        max_real_part=float(max_re),
        spectral_radius=radius,
        modes=modes + defective + neutral + zeros,
        structural_zeros=zeros,
        slowest=slowest,
        fastest=fastest,
        offending=offending,
        neutral=neutral,
        stable_excluding_neutral=not growing,
        damping_threshold=float(damping_threshold),
        lightly_damped=light,
        min_damping_ratio=None if min_zeta is None else float(min_zeta),
    )


def damping_lines(ax, imag_parts, threshold: float = DAMPING_WARNING_ZETA) -> None:
    """Draws the lines of constant damping ratio ζ = ``threshold`` (dashed) and 0.3 (dotted)
    on a pole plot whose eigenvalues have the imaginary parts ``imag_parts`` [rad/s]."""
    im = np.asarray(imag_parts, float)
    top = max(float(np.abs(im).max()) if im.size else 1.0, 1.0)
    omega = np.geomspace(1e-3, 1.5 * top / 0.9, 200)
    for zeta, style in ((threshold, "--"), (0.3, ":")):
        x = -zeta * omega
        y = omega * np.sqrt(1.0 - zeta**2)
        keep = y <= 1.05 * top
        for sign in (1.0, -1.0):
            ax.plot(x[keep], sign * y[keep], style, color="gray", lw=0.8)
        ax.annotate(f"ζ = {zeta:g}", (x[keep][-1], y[keep][-1]), fontsize=7, color="gray")


def pole_plot(path: pathlib.Path, report: StabilityReport, *, title: str = "Closed-loop poles"):
    """Eigenvalues in the complex plane (symlog real axis), unstable ones in red, lightly
    damped ones in orange, with the lines of constant damping ratio ζ = threshold and 0.3
    (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_coop.plots import save_figure

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    re = np.array([m.eigenvalue.real for m in report.modes])
    im = np.array([m.eigenvalue.imag for m in report.modes])
    bad = np.array([m in report.offending for m in report.modes])
    zero = np.array([m in report.structural_zeros for m in report.modes])
    # the flagged modes are listed once per conjugate pair: draw both
    flagged = {x.eigenvalue for x in report.lightly_damped}
    flagged |= {z.conjugate() for z in flagged}
    light = np.array([m.eigenvalue in flagged for m in report.modes], dtype=bool)
    ok = ~bad & ~zero & ~light
    ax.scatter(re[ok], im[ok], s=18, label="decaying")
    if light.any():
        ax.scatter(
            re[light],
            im[light],
            s=40,
            color="tab:orange",
            marker="D",
            label=f"lightly damped (ζ < {report.damping_threshold:g})",
        )
    damping_lines(ax, im, report.damping_threshold)
    if zero.any():
        ax.scatter(
            re[zero],
            im[zero],
            s=30,
            marker="s",
            facecolors="none",
            edgecolors="gray",
            label="structural zero",
        )
    if bad.any():
        ax.scatter(re[bad], im[bad], s=40, color="red", marker="x", label="growing")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel("Re λ [1/s]")
    ax.set_ylabel("Im λ [rad/s]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save_figure(fig, path)
