"""Database figures of the enhanced B-747 model (thesis figs 3.4-3.15, 3.16-3.18, 3.24).

Run (from the project root)::

    PYTHONPATH=fmus/aero:fmus/common .venv/bin/python -m upset_aero_build.figures --out docs/figures

The source databases are imported from the data directory (``--data-dir``, default
``$UPSET_DATA_DIR`` or ``../shared/data``) into a temporary folder, or read from
``--db`` (a folder written by :func:`upset_aero_build.bundle.prebuild`, e.g. ``build/data/aero``).
Every figure plots the models' own outputs (:class:`upset_aero.model.AeroModel` breakdown
terms, stability axes); the coefficient comparison (figs 3.16-3.18) runs a synthetic stall
trajectory (:func:`stall_trajectory`, alpha 0 -> 60 deg) through the original (hold), enhanced
and T2 variants. Not imported by the model (matplotlib is needed only here).
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from upset_aero.model import B747_GEOMETRY, GROUPS, AeroModel
from upset_aero.state import AeroState
from upset_common.frames import body_to_stability_coefficients

R = math.radians
G = {g: i for i, g in enumerate(GROUPS)}
C = {c: i for i, c in enumerate(("CL", "CD", "CY", "Cl", "Cm", "Cn"))}
FLAPS = (0.0, 1.0, 5.0, 10.0, 20.0, 25.0, 30.0)
ALPHA = np.arange(-5.0, 85.01, 0.5)
V_REF, RHO_REF, MACH_REF = 100.0, 1.1, 0.3
SPAN, CHORD = B747_GEOMETRY.span, B747_GEOMETRY.chord


def default_data_dir() -> Path:
    env = os.environ.get("UPSET_DATA_DIR")
    return Path(env) if env else Path(__file__).resolve().parents[3].parent / "shared" / "data"


def base_state(alpha_deg: float = 0.0, beta_deg: float = 0.0, **kw) -> AeroState:
    args = dict(V_tas=V_REF, rho=RHO_REF, mach=MACH_REF, altitude=3000.0)
    args.update(kw)
    return AeroState(alpha=R(alpha_deg), beta=R(beta_deg), **args)


class Models:
    """The variants used by the figures, on one database folder."""

    def __init__(self, folder: Path) -> None:
        self.m = {v: AeroModel(v, folder) for v in ("original_hold", "original_extrapolate", "enhanced",
                                                    "t2", "roll")}

    def term(self, variant: str, st: AeroState, group: str, coefficient: str) -> float:
        res = self.m[variant].evaluate(st)
        if group == "total":
            return float(res.coefficients[C[coefficient]])
        return float(res.breakdown[G[group], C[coefficient]])

    def curve(self, variant: str, alphas, group: str, coefficient: str, **kw) -> np.ndarray:
        return np.array([self.term(variant, base_state(a, **kw), group, coefficient) for a in alphas])

    def increment(self, variant, alphas, group, coefficient, **kw) -> np.ndarray:
        """A control group's term (already an increment) along alpha."""
        return self.curve(variant, alphas, group, coefficient, **kw)


def _save(fig, out: Path, name: str) -> Path:
    path = out / name
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _axes(nrows: int, ncols: int, size=(11.0, 8.0)):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=size, squeeze=False)
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
    return fig, axes


def fig_3_4(m: Models, out: Path) -> Path:
    fig, ax = _axes(2, 2)
    for f in FLAPS:
        for k, coef in enumerate(("CL", "Cm")):
            ax[0, k].plot(ALPHA, m.curve("enhanced", ALPHA, "basic", coef, flaps=R(f), mach=0.2),
                          label=f"δf = {f:g}°")
    for k, coef in enumerate(("CL", "Cm")):
        a = ax[1, k]
        a.plot(ALPHA, m.curve("original_hold", ALPHA, "basic", coef), "--",
               label="original B-747: hold last value")
        a.plot(ALPHA, m.curve("original_extrapolate", ALPHA, "basic", coef), ":",
               label="original B-747: extrapolate")
        a.plot(ALPHA, m.curve("enhanced", ALPHA, "basic", coef), label="extended B-747 (enhanced)")
        a.plot(ALPHA, m.curve("t2", ALPHA, "basic", coef), alpha=0.5, label="NASA T2 (raw)")
        a.set_title(f"(c) compare {coef},basic, β = 0, δf = 0" if k == 0 else "(d) compare Cm,basic")
        a.set_xlabel("α (deg)")
        a.legend(fontsize=7)
    ax[0, 0].set_title("(a) CL,basic(α, β = 0, δf), M 0.2")
    ax[0, 1].set_title("(b) Cm,basic(α, β = 0, δf), M 0.2")
    for a in ax[0]:
        a.set_xlabel("α (deg)")
        a.legend(fontsize=7)
    ax[1, 0].set_ylim(-0.5, 2.5)
    return _save(fig, out, "aero_fig3_4_basic_cl_cm.png")


def stall_trajectory(n: int = 351) -> tuple[np.ndarray, list[AeroState]]:
    """Synthetic stall (thesis fig 3.16 style): 10 s trimmed, full back column, alpha 3 -> ~60 deg
    by 35 s with the pitch rate of that rise, airspeed bleeding 250 -> 120 kt, a growing lateral
    lateral oscillation (beta +-1 deg before the stall, growing to +-6 deg, p up to 10 deg/s),
    a small left-roll aileron input, flaps up."""
    t = np.linspace(10.0, 45.0, n)
    s = np.clip((t - 15.0) / 20.0, 0.0, 1.0)
    alpha = 3.0 + 57.0 * (3 * s**2 - 2 * s**3)                      # smooth 3 -> 60 deg
    alpha_dot = np.gradient(np.radians(alpha), t)
    post = np.clip((alpha - 15.0) / 20.0, 0.0, 1.0)
    phase = 0.9 * (t - 10.0)
    beta = (1.0 + 5.0 * post) * np.sin(phase)                      # small before, larger after stall
    p = np.radians(1.5 + 8.5 * post) * np.sin(phase + 1.0)
    r = np.radians(0.8 + 3.2 * post) * np.sin(phase + 2.0)
    v_kt = 250.0 - 130.0 * np.clip((t - 12.0) / 25.0, 0.0, 1.0)
    elevator = -R(20.0) * np.clip((t - 14.0) / 3.0, 0.0, 1.0)
    states = []
    for k in range(n):
        v = v_kt[k] * 0.514444
        states.append(AeroState(alpha=R(alpha[k]), beta=R(beta[k]), V_tas=v, p=float(p[k]),
                                q=float(alpha_dot[k]), r=float(r[k]), alpha_dot=float(alpha_dot[k]),
                                beta_dot=0.0, rho=0.9, mach=v / 330.0, altitude=4000.0,
                                nz=float(1.0 + 0.3 * math.sin(k / 40)),
                                elevator=float(elevator[k]), stabilizer=R(-2.0),
                                aileron_left_inboard=R(-2.0 - 3.0 * float(post[k])),
                                aileron_right_inboard=R(2.0 + 3.0 * float(post[k]))))
    return t, states


def fig_3_5(m: Models, out: Path) -> Path:
    fig, ax = _axes(1, 2, (11.0, 4.2))
    ax[0, 0].plot(ALPHA, m.curve("t2", ALPHA, "basic", "CD"), label="NASA T2")
    ax[0, 0].plot(ALPHA, m.curve("enhanced", ALPHA, "basic", "CD"), "--", label="extended B-747")
    ax[0, 0].set_title("(a) CD,basic vs α: general trend")
    ax[0, 0].set_xlabel("α (deg)")
    ax[0, 0].legend(fontsize=8)
    t, states = stall_trajectory()
    a = ax[0, 1]
    a.plot(t, [m.term("original_hold", s, "basic", "CD") for s in states], label="original B-747")
    a.plot(t, [m.term("enhanced", s, "basic", "CD") for s in states], label="extended B-747")
    a.set_xlabel("time (s)")
    a.set_ylabel("CD,basic")
    a.set_title("(b) under-prediction of CD at higher α (stall trajectory)")
    a2 = a.twinx()
    a2.plot(t, [math.degrees(s.alpha) for s in states], "k:", label="α")
    a2.set_ylabel("α (deg)")
    a.legend(fontsize=8, loc="upper left")
    return _save(fig, out, "aero_fig3_5_drag.png")


def fig_3_6(m: Models, out: Path) -> Path:
    fig, ax = _axes(1, 3, (14.0, 4.2))
    beta = np.arange(-45.0, 45.01, 1.0)
    for a in (-5.0, 0.0, 5.0, 10.0, 15.0, 20.0):
        b0 = m.term("enhanced", base_state(a), "basic", "Cm")
        o0 = m.term("original_extrapolate", base_state(a), "basic", "Cm")
        orig = [m.term("original_extrapolate", base_state(a, b), "basic", "Cm") - o0 for b in beta]
        ax[0, 0].plot(beta, orig, ":", color="gray")
        ax[0, 0].plot(beta, [m.term("enhanced", base_state(a, b), "basic", "Cm") - b0 for b in beta],
                      label=f"α = {a:g}°")
    ax[0, 0].set_title("(a) ΔCm,basic(α, β, δf = 0)\nextended (solid), original extrapolated (dotted)",
                       fontsize=9)
    model = m.m["enhanced"].variant_model
    for regime, axi in (("pre", ax[0, 1]), ("post", ax[0, 2])):
        lk = model._clb_pre if regime == "pre" else model._clb_post
        xs = lk.table.axes[0].breakpoints
        for x in np.linspace(xs[0], xs[-1], 7):
            axi.plot(beta, [x + float(lk.table.lookup(x, b)[0]) for b in beta], label=f"CL0/CLmax = {x:.2f}")
        axi.set_title(f"(b) β effect on CL,basic: {regime}-stall (CL / CL_max)")
        axi.legend(fontsize=6)
    for a in ax[0]:
        a.set_xlabel("β (deg)")
    ax[0, 0].legend(fontsize=7)
    return _save(fig, out, "aero_fig3_6_sideslip_cl_cm.png")


def fig_3_7(m: Models, out: Path) -> Path:
    fig, ax = _axes(2, 2)
    beta = np.arange(-45.0, 45.01, 1.0)
    for k, (coef, a0) in enumerate((("Cl", 10.0), ("Cn", 0.0))):
        axi = ax[0, k]
        axi.plot(beta, [m.term("original_hold", base_state(a0, b), "basic", coef) for b in beta],
                 label="original B-747")
        axi.plot(beta, [m.term("t2", base_state(a0, b), "basic", coef) for b in beta], label="raw NASA T2")
        axi.plot(beta, [m.term("enhanced", base_state(a0, b), "basic", coef) for b in beta], "--",
                 label="extended B-747")
        axi.set_title(f"({'ab'[k]}) {coef}(α = {a0:g}°, β, δf = 0)")
        axi.legend(fontsize=7)
        axi = ax[1, k]
        for a in (25.0, 40.0, 50.0, 60.0, 70.0):
            axi.plot(beta, [m.term("enhanced", base_state(a, b), "basic", coef) for b in beta],
                     label=f"α = {a:g}°")
        axi.set_title(f"({'cd'[k]}) {coef}(α, β, δf = 0) at higher α "
                      f"({'negative' if coef == 'Cl' else 'positive'} slope = stable)")
        axi.legend(fontsize=7)
    for a in ax.ravel():
        a.set_xlabel("β (deg)")
    return _save(fig, out, "aero_fig3_7_cl_cn_beta.png")


def _control_alpha_fig(m: Models, out: Path, name: str, panels) -> Path:
    fig, ax = _axes(len(panels), 1, (9.0, 3.6 * len(panels)))
    for axi, (title, group, coef, cases) in zip(ax[:, 0], panels, strict=True):
        for label, kw, style in cases:
            axi.plot(ALPHA, m.increment("enhanced", ALPHA, group, coef, **kw), style, label=label)
        axi.set_title(title)
        axi.set_xlabel("α (deg)")
        axi.legend(fontsize=7, ncol=2)
    return _save(fig, out, name)


def fig_3_9(m: Models, out: Path) -> Path:
    stab = [(f"δs = {d:g}°", dict(stabilizer=R(d)), "-") for d in (-12.0, -6.0, 0.0, 3.0)]
    elev = [(f"δe = {d:g}°", dict(elevator=R(d)), "-") for d in (-23.0, -12.0, 0.0, 8.0, 17.0)]
    stab10 = [(lbl, {**kw, "flaps": R(10.0)}, st) for lbl, kw, st in stab]
    return _control_alpha_fig(m, out, "aero_fig3_9_elevator_stabilizer.png", [
        ("(a) ΔCm,δs(α, β = 0, δs, δf = 0)", "stabilizer", "Cm", stab),
        ("(a) ΔCm,δe(α, β = 0, δe, δf = 0)", "elevator", "Cm", elev),
        ("(b) ΔCD,δs(α, β = 0, δs, δf = 10°)", "stabilizer", "CD", stab10),
        ("(b) ΔCD,δe(α, β = 0, δe)", "elevator", "CD", elev)])


def _aileron(d_deg: float, **kw) -> dict:
    """Aileron command δa (+ = left TE down / right TE up: roll right), inboard and outboard alike."""
    d = R(d_deg)
    return dict(aileron_left_inboard=d, aileron_right_inboard=-d, aileron_left_outboard=d,
                aileron_right_outboard=-d, **kw)


def _compare_control(m: Models, ax, group, coef, kw, title):
    for variant, style, label in (("original_hold", ":", "original B-747"), ("t2", "-", "raw NASA T2"),
                                  ("enhanced", "--", "extended B-747")):
        ax.plot(ALPHA, m.increment(variant, ALPHA, group, coef, **kw), style, label=label)
    scale = m.m["enhanced"].variant_model.control_scale.get(group)
    if scale is not None:
        ax.plot(ALPHA, scale * m.increment("t2", ALPHA, group, coef, **kw), "-.", alpha=0.7,
                label=f"fitted NASA T2 (x {scale:.3f})")
    ax.set_title(title)
    ax.set_xlabel("α (deg)")
    ax.legend(fontsize=7)


def fig_3_10(m: Models, out: Path) -> Path:
    fig, ax = _axes(3, 1, (9.0, 10.0))
    for k, d in enumerate((-20.0, 20.0)):
        _compare_control(m, ax[k, 0], "aileron", "Cl", _aileron(d, flaps=R(10.0)),
                         f"(a) ΔCl,δa(α, β = 0, δa = {d:+g}°, δf = 10°)")
    for b in (-20.0, -10.0, 0.0, 10.0, 20.0):
        ax[2, 0].plot(ALPHA, m.increment("enhanced", ALPHA, "aileron", "Cl", beta_deg=b,
                                         **_aileron(-20.0, flaps=R(10.0))), label=f"β = {b:g}°")
    ax[2, 0].set_title("(b) ΔCl,δa(α, β, δa = -20°, δf = 10°), extended")
    ax[2, 0].legend(fontsize=7)
    return _save(fig, out, "aero_fig3_10_aileron.png")


def fig_3_11(m: Models, out: Path) -> Path:
    fig, ax = _axes(3, 1, (9.0, 10.0))
    for k, d in enumerate((-25.0, 25.0)):
        _compare_control(m, ax[k, 0], "rudder", "Cn", dict(rudder=R(d)),
                         f"(a) ΔCn,δr(α, β = 0, δr = {d:+g}°)")
    for b in (-20.0, -10.0, 0.0, 10.0, 20.0):
        ax[2, 0].plot(ALPHA, m.increment("enhanced", ALPHA, "rudder", "Cn", beta_deg=b, rudder=R(-25.0)),
                      label=f"β = {b:g}°")
    ax[2, 0].set_title("(b) ΔCn,δr(α, β, δr = -25°), extended")
    ax[2, 0].legend(fontsize=7)
    return _save(fig, out, "aero_fig3_11_rudder.png")


#: Illustrative panel positions [deg] for fig 3.12 (panel 1 = left tip): speed brake handle 0.4,
#: right-roll wheel (right-wing flight spoilers up), and both combined.
SPOILER_CASES = {
    "speed brake (handle 0.4)": tuple([18.0] * 4 + [8.0] * 4 + [18.0] * 4),
    "combined (handle 0.4 + wheel)": tuple([8.0] * 4 + [8.0] * 4 + [38.0] * 4),
    "wheel only": tuple([0.0] * 8 + [20.0] * 4),
}


def fig_3_12(m: Models, out: Path) -> Path:
    fig, ax = _axes(1, 2, (12.0, 4.2))
    a = np.arange(0.0, 85.01, 1.0)
    for label, panels in SPOILER_CASES.items():
        kw = dict(spoilers=tuple(R(x) for x in panels))
        ax[0, 0].plot(a, m.increment("enhanced", a, "spoiler", "CD", **kw), label=label)
        ax[0, 1].plot(a, m.increment("enhanced", a, "spoiler", "Cl", **kw), label=label)
    ax[0, 0].set_title("(a) ΔCD,δspo(α, β = 0), extended")
    ax[0, 1].set_title("(b) ΔCl,δspo(α, β = 0), extended")
    for x in ax[0]:
        x.set_xlabel("α (deg)")
        x.legend(fontsize=7)
    return _save(fig, out, "aero_fig3_12_spoilers.png")


def _rate_state(alpha_deg: float, rate: str, value: float) -> AeroState:
    """Pure nondimensional rate ``value`` (q^ about y; p^ / r^ in stability axes, eqs 3.24-3.26)."""
    a = R(alpha_deg)
    if rate == "q":
        return base_state(alpha_deg, q=value * 2 * V_REF / CHORD)
    w = value * 2 * V_REF / SPAN
    if rate == "p":
        return base_state(alpha_deg, p=w * math.cos(a), r=w * math.sin(a))
    return base_state(alpha_deg, p=-w * math.sin(a), r=w * math.cos(a))


def _t2_fo(m: Models, table: str, alpha_deg: float, value: float, coef: str) -> float:
    """Raw T2 forced-oscillation increment (zero-rate value removed) in stability axes."""
    t2 = m.m["t2"].variant_model.t2
    t = getattr(t2, f"t_{table}")
    a = R(alpha_deg)
    body = t.lookup(alpha_deg, value) - t.lookup(alpha_deg, 0.0)
    stability = body_to_stability_coefficients(body.tolist(), math.cos(a), math.sin(a))
    return stability[C[coef]]


def _dynamic_fig(m: Models, out: Path, name: str, rate: str, rates, coefs, a_range) -> Path:
    fig, ax = _axes(3, len(coefs), (6.0 * len(coefs), 10.0))
    alphas = np.arange(a_range[0], a_range[1] + 0.01, 1.0)
    for k, (coef, table) in enumerate(coefs):
        for v in rates:
            ax[0, k].plot(alphas, [_t2_fo(m, table, a, v, coef) for a in alphas], label=f"{table}^ = {v:g}")
            ax[1, k].plot(alphas, [m.term("original_hold", _rate_state(a, rate, v), "dynamic", coef)
                                   for a in alphas], label=f"{rate}^ = {v:g}")
        ax[0, k].set_title(f"raw NASA T2 forced oscillation: Δ{coef}(α, {table}^)")
        ax[1, k].set_title(f"original B-747 dynamic data: Δ{coef}(α, {rate}^)")
        rr = np.linspace(min(rates), max(rates), 41)
        for a in (-5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0, 60.0):
            if a_range[0] <= a <= a_range[1]:
                ax[2, k].plot(rr, [m.term("enhanced", _rate_state(a, rate, v), "dynamic", coef) for v in rr],
                              label=f"α = {a:g}°")
        ax[2, k].set_title(f"enhanced Δ{coef} vs {rate}^ (pure {rate}^" + (", stability axes)" if rate != "q"
                                                                            else ")"), fontsize=9)
        ax[2, k].set_xlabel(f"{rate}^")
        for j in (0, 1):
            ax[j, k].set_xlabel("α (deg)")
        for j in range(3):
            ax[j, k].legend(fontsize=6, ncol=2)
    return _save(fig, out, name)


def fig_3_13(m: Models, out: Path) -> Path:
    q = (-0.0075, -0.0032, -0.0013, 0.0, 0.0013, 0.0032, 0.0075)
    return _dynamic_fig(m, out, "aero_fig3_13_dynamic_longitudinal.png", "q", q, (("CL", "q"), ("Cm", "q")),
                        (-5.0, 50.0))


def fig_3_14(m: Models, out: Path) -> Path:
    p = (-0.107, -0.038, -0.009, 0.0, 0.009, 0.038, 0.107)
    return _dynamic_fig(m, out, "aero_fig3_14_dynamic_roll.png", "p", p, (("Cl", "p"), ("Cn", "p")),
                        (-5.0, 85.0))


def fig_3_15(m: Models, out: Path) -> Path:
    r = (-0.112, -0.038, -0.009, 0.0, 0.009, 0.038, 0.112)
    return _dynamic_fig(m, out, "aero_fig3_15_dynamic_yaw.png", "r", r, (("Cl", "r"), ("Cn", "r")),
                        (-5.0, 60.0))


def fig_3_16_to_18(m: Models, out: Path) -> list[Path]:
    t, states = stall_trajectory()
    fig, ax = _axes(3, 3, (13.0, 8.0))
    series = {
        "α (deg)": [math.degrees(s.alpha) for s in states], "β (deg)": [math.degrees(s.beta) for s in states],
        "V (kt)": [s.V_tas / 0.514444 for s in states], "p (deg/s)": [math.degrees(s.p) for s in states],
        "q (deg/s)": [math.degrees(s.q) for s in states], "r (deg/s)": [math.degrees(s.r) for s in states],
        "δe (deg)": [math.degrees(s.elevator) for s in states],
        "δa left inboard (deg)": [math.degrees(s.aileron_left_inboard) for s in states],
        "nz (g)": [s.nz for s in states],
    }
    for axi, (label, y) in zip(ax.ravel(), series.items(), strict=True):
        axi.plot(t, y)
        axi.set_ylabel(label)
        axi.set_xlabel("time (s)")
    paths = [_save(fig, out, "aero_fig3_16_stall_trajectory.png")]
    values = {}   # AeroModel reuses its result arrays: copy per state
    for v in ("original_hold", "enhanced", "t2"):
        rows = []
        for s in states:
            res = m.m[v].evaluate(s)
            rows.append(np.concatenate([res.coefficients, res.breakdown.ravel()]))
        values[v] = np.array(rows)
    for name, coefs, title in (("aero_fig3_17_comparison_longitudinal.png", ("CL", "CD", "Cm"), "long."),
                               ("aero_fig3_18_comparison_lateral.png", ("CY", "Cl", "Cn"), "lateral")):
        fig, ax = _axes(3, 3, (13.0, 8.5))
        for i, coef in enumerate(coefs):
            for j, group in enumerate(("total", "basic", "dynamic")):
                label = group
                axi = ax[i, j]
                for v, style in (("original_hold", ":"), ("enhanced", "-"), ("t2", "--")):
                    col = C[coef] if group == "total" else 6 + 6 * G[group] + C[coef]
                    axi.plot(t, values[v][:, col], style, label=v.replace("_hold", " (hold)"))
                axi.set_title(f"{coef} {label} ({title})", fontsize=9)
                axi.set_xlabel("time (s)")
                axi.legend(fontsize=6)
        paths.append(_save(fig, out, name))
    return paths


def fig_3_24(m: Models, out: Path) -> Path:
    a = np.arange(0.0, 85.01, 1.0)
    fig, ax = _axes(1, 3, (14.0, 4.2))

    def d_beta(v):
        return np.array([(m.term(v, base_state(x, 2.0), "basic", c)
                          - m.term(v, base_state(x, -2.0), "basic", c)) / 4.0
                         for x in a for c in ("Cl", "Cn")]).reshape(-1, 2)

    def clp(v):   # pure body-axis roll: the T2 part is the roll forced-oscillation data (Kalviste case 3)
        dp = 0.02
        w = dp * 2 * V_REF / SPAN
        return np.array([(m.term(v, base_state(x, p=w), "dynamic", "Cl")
                          - m.term(v, base_state(x, p=-w), "dynamic", "Cl")) / (2 * dp) for x in a])

    for v, style in (("t2", ":"), ("enhanced", "-"), ("roll", "--")):
        d = d_beta(v)
        ax[0, 0].plot(a, d[:, 0], style, label=v)
        ax[0, 1].plot(a, d[:, 1], style, label=v)
        ax[0, 2].plot(a, clp(v), style, label=v)
    for axi, title in zip(ax[0], ("Cl_β [1/deg] (> 0 unstable)", "Cn_β [1/deg] (< 0 unstable)",
                                  "Cl_p, body roll p^ (> 0 unstable)"), strict=True):
        axi.set_title(title)
        axi.set_xlabel("α (deg)")
        axi.axhline(0.0, color="k", lw=0.6)
        axi.legend(fontsize=8)
    return _save(fig, out, "aero_fig3_24_roll_profile.png")


FIGURES = (fig_3_4, fig_3_5, fig_3_6, fig_3_7, fig_3_9, fig_3_10, fig_3_11, fig_3_12, fig_3_13, fig_3_14,
           fig_3_15, fig_3_16_to_18, fig_3_24)


def make_figures(out: Path, db: Path | None = None, data_dir: Path | None = None) -> list[Path]:
    """Write every figure into ``out``; returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        if db is None:
            from .bundle import prebuild

            db = prebuild(Path(data_dir or default_data_dir()), Path(tmp))[0]
        models = Models(Path(db))
        paths: list[Path] = []
        for fn in FIGURES:
            made = fn(models, out)
            paths.extend(made if isinstance(made, list) else [made])
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Enhanced B-747 database figures (thesis 3.4-3.18, 3.24)")
    parser.add_argument("--out", type=Path, default=Path("docs/figures"))
    parser.add_argument("--db", type=Path, default=None, help="folder with the built aero databases")
    parser.add_argument("--data-dir", type=Path, default=None, help="source data directory")
    args = parser.parse_args(argv)
    for p in make_figures(args.out, args.db, args.data_dir):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

