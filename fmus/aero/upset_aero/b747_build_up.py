"""Baseline ("original") Boeing 747-100 aerodynamic model: thesis eqs 3.7-3.12.

The build-up is that of Boeing D6-30643 (Hanke & Nordwall, NASA CR-114494) as
digitised in the FlightGear 747-400 JSBSim model (see ``upset_aero_build.import_b747``);
every term names its D6-30643 graph. Coefficients are in stability axes,
referred to the 747-100 reference geometry (S = 5500 ft2, b = 195.68 ft,
cbar = 27.31 ft; b747_facts.json ``geometry``) and to 25 % MAC.

Angle of attack: the tables are indexed by ``alpha_wing = alpha_FRL + 2 deg``
(``alpha_offset_deg``), the reading that reproduces CR-2144 trim lift (see
docs/aero_b747.md, "Which angle of attack").

Terms the digitisation lacks are filled with public CR-2144 values
(:data:`CN_DA_PER_RAD`) or a peer value (:data:`FLIGHT_SPOILER_CD_FULL`), or
left at zero where no public value exists (ailerons on CL/Cm/CD/CY, spoilers on
Cm/CY, rudder on Cm); docs/aero_b747.md lists them.

Envelope behaviour (thesis figs 3.4 c, d): on the alpha and sideslip axes the
tables hold their edge value (:attr:`OutOfRange.HOLD`, variant
``original_hold``) or extrapolate linearly (``original_extrapolate``); all
other axes (Mach, altitude, flaps, speed, deflections) hold. Where the build-up
multiplies by alpha or beta (aeroelastic slope terms, sideslip derivatives) the
hold variant holds that factor too, so every coefficient keeps its edge value. Inputs beyond
the data raise :class:`~.state.OutOfDatabase` bits.
"""

from __future__ import annotations

import math
import operator
from bisect import bisect_right
from pathlib import Path

import numpy as np

from upset_common.frames import body_to_stability_rates
from upset_common.physics import (
    AIR_GAS_CONSTANT,
    FOOT,
    ISA_SEA_LEVEL_DENSITY,
    KNOT,
    RAD_PER_DEG,
    STANDARD_GRAVITY,
)

from .database import load_b747_tables
from .state import COEFFICIENTS, AeroState, AeroTerms, OutOfDatabase
from .tables import Axis, OutOfRange, PreLookup, Table

# ---------------------------------------------------------------- constants (SI unless named)
FT = FOOT                        #: m per ft
RHO_SL = ISA_SEA_LEVEL_DENSITY   #: ISA sea-level density [kg/m3]
#: Reference geometry of the D6-30643 tables (b747_facts.json geometry.S_ft2, b_ft, cbar_ft).
S_REF = 5500.0 * FT * FT         #: [m2]
B_REF = 195.68 * FT              #: [m]
CBAR_REF = 27.31 * FT            #: [m]
CG_REF_FRAC = 0.25               #: data reference CG (b747_facts.json geometry.reference_cg_frac_cbar)
#: alpha_wing - alpha_FRL used to index the tables (b747_facts.json geometry.wing_incidence_deg;
#: confirmed against CR-2144 trim lift, docs/aero_b747.md).
ALPHA_OFFSET_DEG = 2.0
#: Main-gear height below the CG used for the ground-effect factors KA, KB (graphs 3.0-17,
#: 19.0-3 are functions of gear height); 18 ft as in the Gijsrooy model (peer value).
GEAR_BELOW_CG_FT = 18.0
#: Full rudder deflection of the D6-30643 rudder terms (factor 2.294/rad = 1/25 deg).
RUDDER_FULL_DEG = 25.0
#: Yawing moment due to aileron, per rad of total inboard deflection (left - right, TE down),
#: outboard effects included: not in the digitisation. CR-2144 Table IX-2 FC2 (flaps 20)
#: 0.0064, Table IX-1 FC1 (flaps 30) 0.0083; flaps up: Etkin FC9 Cn_da = -0.0001973 with
#: Etkin's opposite aileron sign -> +0.0002 (b747_facts.json nondimensional_derivatives).
CN_DA_FLAPS_DEG = (0.0, 20.0, 30.0)
CN_DA_PER_RAD = (0.0002, 0.0064, 0.0083)
#: Drag of the ten flight spoilers (panels 1-5, 8-12) at full deflection, all panels up: not in
#: the digitisation (its graph 3.0-12 covers the ground spoilers 6, 7 only). Peer value: JSBSim
#: B747.xml CD_speedbrake = 0.017 (b747_facts.json peer_models.JSBSim_B747.aero), shared over
#: the panels in proportion to their deflection fraction.
FLIGHT_SPOILER_CD_FULL = 0.017
#: Spoiler panel limits [deg] (b747_facts.json control_surfaces Gijsrooy spoiler_panels_max_deg).
SPOILER_MAX_DEG = (45.0, 45.0, 45.0, 45.0, 20.0, 20.0, 20.0, 20.0, 45.0, 45.0, 45.0, 45.0)
#: Deflection limits [deg] (thesis Table 3.1; elevator: union of inboard -25/+15 and outboard -23/+17).
LIMITS_DEG = {
    "elevator": (-25.0, 17.0), "stabilizer": (-12.0, 3.0),
    "aileron_inboard": (-20.0, 20.0), "aileron_outboard": (-25.0, 15.0),
    "rudder": (-25.0, 25.0), "flaps": (0.0, 30.0),
}
#: Data coverage used for the out-of-database flags (b747_facts.json coverage_of_D6-30643_digitisation).
ALPHA_WING_RANGE_DEG = (-5.0, 25.0)
BETA_MAX_DEG = 15.0
MACH_MAX = 0.97
DENSITY_ALTITUDE_RANGE_FT = (-1000.0, 40000.0)

#: Spoiler panels (1-based) per wing, and the D6-30643 spoiler groups.
LEFT_PANELS = (1, 2, 3, 4, 5)
RIGHT_PANELS = (8, 9, 10, 11, 12)
SINGLE_PANELS = (1, 5, 8, 12)        #: graphs 5.0-17 / 6.0-12 'individual panel' curves
GROUP_PANELS = (2, 3, 4, 9, 10, 11)  #: curves for the group of 3 panels, x 0.33 per panel
GROUP_SHARE = 0.33

#: Axis variables whose out-of-range policy is the variant's (all others hold).
ENVELOPE_VARIABLES = ("alpha_wing_deg", "beta_deg")
#: Variables known only after the lift build-up (second evaluation phase).
LATE_VARIABLES = ("CL_star",)
#: Tables looked up per side with a state-dependent variable (not pre-located).
PER_SIDE_TABLES = ("KdAI", "dCloutboardailerons#0", "dCloutboardailerons#1")

TERM_GROUPS: tuple[str, ...] = (
    "basic", "aeroelastic", "cg", "dynamic", "nz", "stabilizer", "elevator", "aileron",
    "spoiler", "rudder", "gear", "ground_effect",
)

_C = {name: i for i, name in enumerate(COEFFICIENTS)}
_SPOILER_VARIABLES = tuple(f"spoiler_{i + 1}_deg" for i in range(12))


def density_altitude_ft(rho: float) -> float:
    """ISA density altitude [ft] of density rho [kg/m3] (troposphere and lower stratosphere)."""
    rho_11km = 0.363918  # ISA density at 11 km
    if rho >= rho_11km:
        h = 44330.77 * (1.0 - (rho / RHO_SL) ** (1.0 / 4.2558797))
    else:
        h = 11000.0 + AIR_GAS_CONSTANT * 216.65 / STANDARD_GRAVITY * math.log(rho_11km / rho)
    return h / FT


def _interp(x: float, xs: tuple[float, ...], ys: tuple[float, ...]) -> float:
    """Piecewise-linear interpolation held at the ends (``np.interp`` in float math)."""
    if x <= xs[0]:
        return float(ys[0])
    n = len(xs) - 1
    if x >= xs[n]:
        return float(ys[n])
    j = bisect_right(xs, x) - 1
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    return slope * (x - xs[j]) + ys[j]


#: Spoiler panels as (0-based index, side sign, single-panel curve?), graphs 5.0-17 and 6.0-11/12.
_PANEL_SIDES = tuple((n - 1, -1.0 if n in LEFT_PANELS else 1.0, n in SINGLE_PANELS)
                     for n in LEFT_PANELS + RIGHT_PANELS)
_CNSP_KEYS = tuple(f"dCnsp[{n - 1}]" for n in LEFT_PANELS + RIGHT_PANELS)
_CLSP_KEYS = tuple(f"dCLspoilers#{i}" for i in range(12))
_FLIGHT_PANELS = tuple((i - 1, SPOILER_MAX_DEG[i - 1]) for i in LEFT_PANELS + RIGHT_PANELS)
#: Deflection limits of the CONTROL flag, in the order B747Original._flags reads the surfaces.
_CONTROL_LIMITS = tuple(LIMITS_DEG[n] for n in ("elevator", "stabilizer", "rudder", "aileron_inboard",
                                               "aileron_inboard", "aileron_outboard", "aileron_outboard"))
_ALPHA_LOW, _ALPHA_HIGH, _BETA, _MACH, _ALTITUDE, _FLAPS, _CONTROL = (
    int(OutOfDatabase.ALPHA_LOW), int(OutOfDatabase.ALPHA_HIGH), int(OutOfDatabase.BETA),
    int(OutOfDatabase.MACH), int(OutOfDatabase.ALTITUDE), int(OutOfDatabase.FLAPS),
    int(OutOfDatabase.CONTROL))
_mul = operator.mul


def _fraction(pl: PreLookup, extrapolate: bool) -> float:
    """The located fraction after the axis policy (as :meth:`Table._fraction`, flags not kept)."""
    f = pl.fraction
    if (pl.below or pl.above) and not extrapolate:
        f = 0.0 if f < 0.0 else 1.0
    return f


def _group_function(table: Table, pls: list[PreLookup], keys: list[str], vals: dict[str, float]):
    """A function that writes the group's outputs into ``vals`` if its located values changed
    (:meth:`Table.kept_lookup`: the same arithmetic as ``table(*pls)``, bit-identical)."""
    lookup = table.kept_lookup(pls)
    names = tuple(keys)
    last: list = [None]

    def run() -> None:
        out = lookup()
        if out is not last[0]:
            vals.update(zip(names, out, strict=True))
            last[0] = out
    return run


class _SideLookup:
    """A per-side single-output table with its own pre-lookups, kept for unchanged inputs.

    Same arithmetic as :meth:`Table.value` (1-D and 3-D weights of :meth:`Table._cell_weights`).
    """

    __slots__ = ("table", "pls", "last", "value", "_scalar", "_ext", "_strides")

    def __init__(self, table: Table) -> None:
        self.table = table
        self.pls = [PreLookup(a) for a in table.axes]
        self.last: tuple[float, ...] | None = None
        self.value = 0.0
        self._scalar = table._scalar_corners
        self._ext = table._extrapolate
        self._strides = table._strides

    def value1(self, x: float) -> float:
        if (x,) != self.last:
            p0, = self.pls
            p0.locate(x)
            a = _fraction(p0, self._ext[0])
            self.value = sum(map(_mul, (1.0 - a, a), self._scalar[p0.index]))
            self.last = (x,)
        return self.value

    def value3(self, x0: float, x1: float, x2: float) -> float:
        values = (x0, x1, x2)
        if values != self.last:
            p0, p1, p2 = self.pls
            p0.locate(x0)
            p1.locate(x1)
            p2.locate(x2)
            ext = self._ext
            a, b, c = _fraction(p0, ext[0]), _fraction(p1, ext[1]), _fraction(p2, ext[2])
            st = self._strides
            ga, gb, gc = 1.0 - a, 1.0 - b, 1.0 - c
            gg, gf, fg, ff = ga * gb, ga * b, a * gb, a * b
            w = (gg * gc, gg * c, gf * gc, gf * c, fg * gc, fg * c, ff * gc, ff * c)
            self.value = sum(map(_mul, w, self._scalar[p0.index * st[0] + p1.index * st[1] + p2.index]))
            self.last = values
        return self.value


class B747Original:
    """The baseline B-747 build-up (eqs 3.7-3.12) on the database written by ``import_b747``.

    ``policy`` is the alpha/beta envelope behaviour (HOLD or EXTRAPOLATE; CLIP_FLAG
    behaves like HOLD and marks the tables). ``cg_frac_mac`` is the CG position as a
    fraction of the MAC (eq. 3.9 term CL (x_cg - 0.25)); it can be changed later.
    ``alpha_offset_deg`` is alpha_wing - alpha_FRL for the table index (2 deg, see module
    doc); ``rudder_drag_scale`` multiplies the doubtful graph 3.0-19 rudder drag.
    """

    def __init__(self, database_path: Path, policy: OutOfRange = OutOfRange.HOLD, *,
                 cg_frac_mac: float = CG_REF_FRAC, alpha_offset_deg: float = ALPHA_OFFSET_DEG,
                 rudder_drag_scale: float = 1.0) -> None:
        self.policy = OutOfRange(policy)
        #: Factor on the graph 3.0-19 rudder drag (1 = as digitised; its magnitude is doubtful,
        #: docs/aero_b747.md "Doubts about the digitisation").
        self.rudder_drag_scale = float(rudder_drag_scale)
        self.cg_frac_mac = float(cg_frac_mac)
        self.alpha_offset_deg = float(alpha_offset_deg)
        tables, self.metadata = load_b747_tables(database_path)
        #: the digitised tables as loaded (key -> table with its variables and breakpoints)
        self.source_tables = tables
        self.graphs = {k: t.graph for k, t in tables.items()}
        self._axes: dict[tuple[str, tuple[float, ...]], tuple[Axis, PreLookup]] = {}
        self._groups: list[tuple[Table, list[PreLookup], list[str], str]] = []
        self._single: dict[str, Table] = {}
        self.values: dict[str, float] = {}        #: last evaluation: table key -> value
        self._build(tables)
        self.variables: dict[str, float] = {}     #: last evaluation: axis variable -> value

    # ------------------------------------------------------------------ setup

    def _variable_of(self, key: str, var: str) -> str:
        """Per-panel spoiler tables read their own panel's deflection."""
        if var != "spoiler_deg":
            return var
        index = int(key.split("#")[1]) if key.startswith("dCLspoilers#") else int(key[key.index("[") + 1:-1])
        return f"spoiler_{index + 1}_deg"

    def _axis(self, var: str, bp: np.ndarray) -> tuple[Axis, PreLookup]:
        k = (var, tuple(float(v) for v in bp))
        if k not in self._axes:
            axis = Axis(var, bp)
            self._axes[k] = (axis, PreLookup(axis))
        return self._axes[k]

    def _policy_of(self, var: str) -> OutOfRange:
        return self.policy if var in ENVELOPE_VARIABLES else OutOfRange.HOLD

    def _build(self, tables) -> None:
        """Stack the tables on the same variables into one table per variable set.

        Tables on the same variables are resampled onto the union of their breakpoints. This is
        exact: a multilinear interpolant restricted to a refined grid is reproduced by multilinear
        interpolation on that grid, and points outside a table's own range are filled with its own
        out-of-range rule (hold, or the linear continuation of its edge cell, which the union
        table's edge cell then continues). One pre-lookup per variable then serves every table.
        """
        by_variables: dict[tuple[str, ...], list[tuple[str, Table, list[int]]]] = {}
        for key, t in tables.items():
            own_axes = [Axis(v, bp) for v, bp in zip(t.variables, t.breakpoints, strict=True)]
            pol = [self._policy_of(v) for v in t.variables]
            own = Table(key, own_axes, t.data[..., None], pol, (key,))
            if key in PER_SIDE_TABLES:
                self._single[key] = own
                continue
            variables = [self._variable_of(key, v) for v in t.variables]
            order = sorted(range(len(variables)), key=lambda k: variables[k])
            by_variables.setdefault(tuple(variables[k] for k in order), []).append((key, own, order))
        for variables, members in by_variables.items():
            union = [np.unique(np.concatenate([own.axes[order[d]].breakpoints for _, own, order in members]))
                     for d in range(len(variables))]
            pairs = [self._axis(v, bp) for v, bp in zip(variables, union, strict=True)]
            mesh = np.meshgrid(*union, indexing="ij")
            stacked = []
            for _, own, order in members:
                inverse = [order.index(k) for k in range(len(order))]   # own axis k <- union dim
                stacked.append(own.lookup_points(*[mesh[inverse[k]] for k in range(len(order))]))
            keys = [key for key, _, _ in members]
            pol = [self._policy_of(v) for v in variables]
            table = Table("+".join(keys), [a for a, _ in pairs], np.stack(stacked, axis=-1), pol, keys)
            phase = "late" if any(v in LATE_VARIABLES for v in variables) else "early"
            self._groups.append((table, [pl for _, pl in pairs], keys, phase))
        self._prelookups = {ph: list({id(pl): pl for _, pls, _, p in self._groups if p == ph
                                      for pl in pls}.values()) for ph in ("early", "late")}
        #: per phase: (variable, pre-lookup) pairs, and one function per table group that looks the
        #: group up again only when the values located on its axes changed since its last lookup
        #: Groups on slow variables only (flaps, spoilers, CG: fixed over most of a run) form the
        #: phase "slow", located and looked up only when one of those inputs changed.
        slow = {"flaps_deg", "cg_percent_mac", *_SPOILER_VARIABLES}
        phase_of = {id(table): ("slow" if all(pl.axis.name in slow for pl in pls) else p)
                    for table, pls, _, p in self._groups}
        self._located = {ph: [(pl.axis.name, pl) for pl in pls] for ph, pls in self._prelookups.items()}
        self._located["early"] = [(n, pl) for n, pl in self._located["early"] if n not in _SPOILER_VARIABLES]
        self._located["slow"] = [(n, pl) for n, pl in self._prelookups_named("early") if n in slow]
        self._run = {ph: [_group_function(table, pls, keys, self.values)
                          for table, pls, keys, _ in self._groups if phase_of[id(table)] == ph]
                     for ph in ("early", "late", "slow")}
        self._slow_inputs: tuple | None = None   # (flaps, cg, spoilers) of the last slow lookup
        self._sides = {(key, slot): _SideLookup(self._single[key])
                       for key in PER_SIDE_TABLES for slot in ("left", "right")}
        missing = [k for k in _REQUIRED_TABLES if k not in tables]
        if missing:
            raise ValueError(f"B-747 database ({self.metadata.get('database')}) lacks tables {missing}")

    def _prelookups_named(self, phase: str) -> list[tuple[str, PreLookup]]:
        return [(pl.axis.name, pl) for pl in self._prelookups[phase]]

    # ------------------------------------------------------------------ evaluation

    def _locate_and_lookup(self, variables: dict[str, float], phase: str) -> None:
        """Locate the phase's variables, then look up each group whose located values changed.

        A group's values depend only on the values located on its axes, so a group whose
        pre-lookups hold the same values as at its last lookup keeps its entries in
        :attr:`values` (flaps-, gear- or spoiler-only groups change rarely).
        """
        for name, pl in self._located[phase]:
            x = variables[name]
            if x != pl.value:
                pl.locate(x)
        for run in self._run[phase]:
            run()

    def coefficients(self, state: AeroState) -> AeroTerms:
        """Stability-axis CL CD CY Cl Cm Cn of eqs 3.7-3.12 with their breakdown and flags."""
        terms, total, flags = self.build_up(state)
        return AeroTerms(total=np.array(total), terms=dict(zip(TERM_GROUPS, [np.array(t) for t in terms],
                                                               strict=True)), flags=flags)

    def breakdown_rows(self, state: AeroState) -> tuple[list[list[float]], list[float], int]:
        """The breakdown rows of :data:`upset_aero.variants.GROUPS` (basic,
        dynamic, controls, elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, other, cg),
        the total and the flags, as plain floats (the fast path of the model's hot loop)."""
        (basic, aeroelastic, cg, dynamic, nz, stabilizer, elevator, aileron, spoiler, rudder, gear,
         ground_effect), total, flags = self.build_up(state)
        other = [a + b + c for a, b, c in zip(aeroelastic, nz, ground_effect, strict=True)]
        controls = [e + s + a + p + r + 0.0 + g for e, s, a, p, r, g
                    in zip(elevator, stabilizer, aileron, spoiler, rudder, gear, strict=True)]
        return ([basic, dynamic, controls, elevator, stabilizer, aileron, spoiler, rudder, [0.0] * 6,
                 gear, other, cg], total, flags)

    def build_up(self, state: AeroState, validate: bool = True) -> tuple[list[list[float]], list[float], int]:
        """Eqs 3.7-3.12 in float math: the :data:`TERM_GROUPS` rows, the total and the flags
        (``validate=False``: the caller has checked the state already)."""
        if validate:
            state.validate()
        st = state
        alpha_w = st.alpha / RAD_PER_DEG + self.alpha_offset_deg
        beta_deg = st.beta / RAD_PER_DEG
        flaps_deg = st.flaps / RAD_PER_DEG
        rho_alt = density_altitude_ft(st.rho)
        variables = self.variables
        slow_inputs = (flaps_deg, self.cg_frac_mac, st.spoilers)
        slow_changed = slow_inputs != self._slow_inputs
        if slow_changed:
            variables.update(zip(_SPOILER_VARIABLES, [sp / RAD_PER_DEG for sp in st.spoilers], strict=True))
        variables.update(
            alpha_wing_deg=alpha_w, beta_deg=beta_deg, flaps_deg=flaps_deg, mach=st.mach,
            density_altitude_ft=rho_alt, ve_kts=st.V_tas * math.sqrt(st.rho / RHO_SL) / KNOT,
            cg_percent_mac=100.0 * self.cg_frac_mac, h_gear_ft=st.altitude / FT - GEAR_BELOW_CG_FT,
            rudder_deg=st.rudder / RAD_PER_DEG)
        # alpha and beta as multipliers (aeroelastic slope terms, beta derivatives): held at the
        # envelope with the tables in the hold variant, so the whole coefficient holds its value
        if self.policy == OutOfRange.EXTRAPOLATE:
            alpha_m, beta_m = alpha_w, beta_deg
        else:
            alpha_m = min(max(alpha_w, ALPHA_WING_RANGE_DEG[0]), ALPHA_WING_RANGE_DEG[1])
            beta_m = min(max(beta_deg, -BETA_MAX_DEG), BETA_MAX_DEG)
        if slow_changed:     # flaps-, CG- and spoiler-only groups (flaps located again below: free)
            self._locate_and_lookup(variables, "slow")
            self._slow_inputs = slow_inputs
        self._locate_and_lookup(variables, "early")
        v = self.values

        ci2v = CBAR_REF / (2.0 * st.V_tas)          # [s]
        bi2v = B_REF / (2.0 * st.V_tas)             # [s]
        ca, sa = math.cos(st.alpha), math.sin(st.alpha)
        p_s, r_s = body_to_stability_rates(st.p, st.r, ca, sa)   # stability-axis rates
        stab_deg, elev_deg = st.stabilizer / RAD_PER_DEG, st.elevator / RAD_PER_DEG
        gear = st.gear
        dn, up = v["CLalpha#0"], v["CLalpha#2"]     # flaps-down / flaps-up switches
        k_rudder = (st.rudder / RAD_PER_DEG) / RUDDER_FULL_DEG
        ge_kb, ge_ka = v["KBge"], v["KAge"]
        f_cl_sp_ge = 1.0 + v["FspoilersGE"] * ge_kb          # graph 5.0-29
        dcg = self.cg_frac_mac - CG_REF_FRAC
        # one list of plain floats per TERM_GROUPS entry while building (speed)
        terms = [[0.0] * 6 for _ in TERM_GROUPS]
        (t_basic, t_aeroelastic, t_cg, t_dynamic, t_nz, t_stabilizer, t_elevator, t_aileron,
         t_spoiler, t_rudder, t_gear, t_ground_effect) = terms

        # ---------------- lift, eq 3.7
        t_basic[0] += (dn * v["CLalpha#1"] + up * v["CLalpha#3"])                 # 2.0-7 / 2.0-8
        t_aeroelastic[0] += (dn * v["dCLae#1"] + up * v["dCLae#3"]                # 2.0-9 / 2.0-10
            + (dn * v["dCLalphaae#1"] + up * v["dCLalphaae#3"]) * alpha_m)           # 2.0-11 / 2.0-12
        t_dynamic[0] += (v["dCLalphadot"] * ci2v * st.alpha_dot                  # 2.0-13
            + v["dCLqdot#0"] * v["dCLqdot#1"] * ci2v * st.q)                         # 2.0-14
        t_nz[0] += ((dn * v["dCLnz#1"] + up * v["dCLnz#3"]) * st.nz)             # 2.0-15 / 2.0-16
        cl_star = t_basic[0] + t_aeroelastic[0] + t_dynamic[0] + t_nz[0]
        t_stabilizer[0] += (v["k_stab"] * v["dCL_stabilizer"] * stab_deg)         # 4.0-19, 2.0-17
        t_elevator[0] += ((v["CLde_inboard"] + v["CLde_outboard"]) * v["k_stab"] * elev_deg)  # 2.0-18/19
        t_ground_effect[0] += (ge_kb * v["dCLge"])                                # 19.0-3, 2.0-32
        t_gear[0] += (gear * v["dCLgear#0"] * v["dCLgear#1"])                     # 2.0-29, 2.0-30
        t_spoiler[0] += (self._spoiler_lift(v) * v["dCLspoilers#12"] * f_cl_sp_ge)  # 2.0-20..26

        # ---------------- drag, eq 3.8 (K = 0 flaps up, 1 flaps extended)
        variables["CL_star"] = cl_star
        self._locate_and_lookup(variables, "late")
        k_flap = v["kCD"]
        t_basic[1] += (k_flap * v["CD0"] + (1.0 - k_flap) * v["CDmach"])          # 3.0-5 / 3.0-8,9
        t_basic[1] += (v["dCDbeta"])                                              # 3.0-19
        t_stabilizer[1] += (k_flap * v["dCD_stabilizer"] * stab_deg)              # 3.0-6, 3.0-7
        t_spoiler[1] += (self._spoiler_drag(v, st, alpha_m))                      # 3.0-12, 3.0-14
        t_gear[1] += (gear * v["dCDgear#0"] * v["dCDgear#1"])                     # 3.0-15, 3.0-16
        t_ground_effect[1] += (ge_ka * v["dCDge"])                                # 3.0-17, 3.0-18
        t_rudder[1] += (self.rudder_drag_scale * v["dCDrudder"])                  # 3.0-19

        # ---------------- side force, eq 3.12
        f_cy_ge = 1.0 + ge_kb * v["FyB"]                                              # 7.0-6
        cy_beta_per_deg = (v["dCybsideslip"] * v["dCybaeroelastic"] - 0.002 * gear) * f_cy_ge  # 7.0-5
        t_basic[2] += (cy_beta_per_deg * beta_m)
        t_dynamic[2] += (bi2v * p_s * (v["Cyp#0"] * v["Cyp#1"] + v["Cyp#2"] * v["Cyp#3"])  # 7.0-7
            + bi2v * r_s * v["Cyr#0"] * v["Cyr#1"])                                  # 7.0-8, 7.0-9
        cy_rudder = k_rudder * (v["CyRu"] * v["CyRuaeroelastic"] + v["CyRl"] * v["CyRlaeroelastic"])
        t_rudder[2] += (cy_rudder)                                                # 7.0-13..15

        # ---------------- rolling moment, eq 3.10
        f_beta_ge = 1.0 + v["Fbeta"] * ge_kb                                          # 5.0-11
        cl_beta_per_deg = ((dn * v["Clb#1"] + up * v["Clb#3"]) * v["Clb#4"] * v["Clb#5"]  # 5.0-7..10
                           - 0.0003 * gear) * f_beta_ge
        t_basic[3] += (cl_beta_per_deg * beta_m)
        t_dynamic[3] += (v["Clp#0"] * v["Clp#1"] * p_s * bi2v                     # 5.0-12, 5.0-13
            + v["Clr"] * v["dClraeroelastic"] * r_s * bi2v)                          # 5.0-14, 5.0-15
        t_spoiler[3] += (self._spoiler_roll(v, st) * v["ClspM"] * f_cl_sp_ge)     # 5.0-17, 18, 29
        t_aileron[3] += (self._aileron_roll(v, st, alpha_w, flaps_deg) * f_cl_sp_ge)  # 5.0-22..27
        t_rudder[3] += (k_rudder * (v["dClRu"] * v["dClRu_aeroelastic"]
                                        + v["dClRl"] * v["dClRl_aeroelastic"]))

        # ---------------- pitching moment, eq 3.9 (D6-30643 data about 25 % MAC)
        t_basic[4] += (v["Cmalpha"] + v["dCmsideslip"])                           # 4.0-8,9 / 4.0-36
        t_aeroelastic[4] += (dn * v["dCm_aeroelasticity#1"] + up * v["dCm_aeroelasticity#3"]  # 4.0-11/12
            + (dn * v["dCm_alphaae#1"] + up * v["dCm_alphaae#3"]) * alpha_m)         # 4.0-13/14
        t_dynamic[4] += (v["dCmrateaoa#0"] * v["dCmrateaoa#1"] * ci2v * st.alpha_dot  # 4.0-15
            + v["Cmq"] * ci2v * st.q)                                                # 4.0-16
        t_nz[4] += ((dn * v["dCmdnz#1"] + up * v["dCmdnz#3"]) * st.nz)           # 4.0-17 / 4.0-18
        t_stabilizer[4] += (stab_deg * v["dCm_stabilizer#0"] * v["dCm_stabilizer#1"])  # 4.0-20, 4.0-19
        t_elevator[4] += (elev_deg * v["k_stab"] * (v["Cmde_inboard"] + v["Cmde_outboard"]))  # 4.0-21/22
        t_gear[4] += (gear * v["dCmgear#0"] * v["dCmgear#1"])                     # 4.0-33, 4.0-34
        t_ground_effect[4] += (ge_kb * v["dCmge"])                                # 19.0-9

        # ---------------- yawing moment, eq 3.11
        f_cn_ge = 1.0 + ge_kb * v["Fnbeta"]                                           # 6.0-7
        arm_lat = dcg * CBAR_REF / B_REF          # CG shift of the side force, as in the D6 build-up
        t_basic[5] += (beta_m * (v["Cnb_alpha"] * v["Cnb_aeroelastic"] * f_cn_ge  # 6.0-6
                                       + cy_beta_per_deg * arm_lat))
        t_dynamic[5] += (v["Cnb_rate#0"] * v["Cnb_rate#1"] * st.beta_dot * bi2v   # 6.0-8
            + (v["Cnp#0"] * v["Cnp#1"] + v["Cnp#2"] * v["Cnp#3"]
               + v["Cnp#4"] * v["Cnp#5"]) * p_s * bi2v                                 # 6.0-9
            + v["Cnr#0"] * v["Cnr#1"] * v["Cnr#2"] * r_s * bi2v)                    # 6.0-10
        t_spoiler[5] += (self._spoiler_yaw(v, st) * v["CnspM"] * (1.0 + v["FCnspoilersGE"] * ge_kb))
        t_aileron[5] += (_interp(flaps_deg, CN_DA_FLAPS_DEG, CN_DA_PER_RAD)       # CR-2144 (missing)
            * (st.aileron_left_inboard - st.aileron_right_inboard))
        t_rudder[5] += (k_rudder * (v["CnRu"] * v["CnRuaeroelastic"] + v["CnRl"] * v["CnRlaeroelastic"])
            + cy_rudder * arm_lat)                                                   # 6.0-19..21

        # ---------------- CG term of eq 3.9: CL (x_cg - 0.25)
        cl_total = 0.0
        for t in terms:
            cl_total += t[0]
        t_cg[4] += (cl_total * dcg)

        return terms, [sum(col) for col in zip(*terms, strict=True)], self._flags(st, alpha_w, beta_deg,
                                                                                  rho_alt)

    # ------------------------------------------------------------------ spoilers and ailerons

    @staticmethod
    def _spoiler_lift(v: dict[str, float]) -> float:
        """Sum of the panel lift increments before the Mach and ground factors (graphs 2.0-20..26)."""
        t = [v[k] for k in _CLSP_KEYS]                      # deflection fraction of each panel
        tip = 0.5 * v["dCLsp45[0]"] * v["dCLsp_aeroelastic[2]"]
        mid = v["dCLsp45[1]"] * v["dCLsp_aeroelastic[1]"]
        single = v["dCLsp45[0]"] * v["dCLsp_aeroelastic[0]"]
        ground = v["dCLsp45[2]"] * v["dCLsp_aeroelastic[0]"]
        return ((t[0] + t[11]) * tip + (t[1] + t[2] + t[3] + t[8] + t[9] + t[10]) / 3.0 * mid
                + (t[4] + t[7]) * single + (t[5] + t[6]) / 2.0 * ground)

    @staticmethod
    def _spoiler_drag(v: dict[str, float], st: AeroState, alpha_w: float) -> float:
        """Ground-spoiler drag (graph 3.0-12, 3.0-14) plus the flight-spoiler peer value."""
        if not any(st.spoilers):     # all panels at 0: every term below is exactly 0.0
            return 0.0
        sp_deg = [s / RAD_PER_DEG for s in st.spoilers]
        ground = (v["dCDsp#0"] + v["dCDsp#1"] * (alpha_w - 4.0)) * (sp_deg[5] + sp_deg[6]) / 40.0
        fd_kb = v["FD"] * v["KBge"]
        cd = ground * (1.0 + fd_kb) + 0.05 * fd_kb * sum(sp_deg) / (45.0 * 12.0)
        frac = sum(min(max(sp_deg[i], 0.0), m) / m for i, m in _FLIGHT_PANELS)
        return cd + FLIGHT_SPOILER_CD_FULL * frac / len(_FLIGHT_PANELS)

    @staticmethod
    def _spoiler_roll(v: dict[str, float], st: AeroState) -> float:
        """Panel rolling moments (graph 5.0-17: per 45 deg, left panels negative)."""
        sp = st.spoilers
        if not any(sp):              # all panels at 0: the sum is exactly 0.0
            return 0.0
        single, group = v["dClsp1"], GROUP_SHARE * v["dClsp2"]
        total = 0.0
        for i, side, is_single in _PANEL_SIDES:
            total += side * (single if is_single else group) * (sp[i] / RAD_PER_DEG) / 45.0
        return total

    @staticmethod
    def _spoiler_yaw(v: dict[str, float], st: AeroState) -> float:
        """Panel yawing moments (graphs 6.0-11, 6.0-12: left panels negative)."""
        single, group = v["dCnsp1"], GROUP_SHARE * v["dCnsp2"]
        total = 0.0
        for (_, side, is_single), key in zip(_PANEL_SIDES, _CNSP_KEYS, strict=True):
            total += side * (single if is_single else group) * v[key]
        return total

    def _aileron_roll(self, v: dict[str, float], st: AeroState, alpha_w: float, flaps_deg: float) -> float:
        """Inboard (graphs 5.0-22..25) plus outboard (5.0-26, 27) aileron rolling moment.

        Signs (ICD, TE down positive): a left aileron down rolls right (Cl > 0). The inboard
        effectiveness KdAI is odd, so the pair gives (KdAI(dL) - KdAI(dR)) times the per-aileron
        effect; the D6 build-up's factor 2 is that sum for antisymmetric deflection. Graph 5.0-27
        gives |Cl| 0.015 at 25 deg TE up and 0.008 at 15 deg TE down per outboard aileron
        (thesis Table 3.1 range -25/+15); the digitisation lists the curves with the left/right
        labels of its own sign convention, so table #1 is the left and #0 the right aileron here.
        """
        left_in, right_in = st.aileron_left_inboard / RAD_PER_DEG, st.aileron_right_inboard / RAD_PER_DEG
        sides = self._sides
        inboard = ((sides["KdAI", "left"].value1(left_in) - sides["KdAI", "right"].value1(right_in))
                   * v["Clinboardeffect"] * v["dClinboardaeroelastic"] * v["dCl_rera_inboard_aeroelastic"])
        left_out, right_out = st.aileron_left_outboard / RAD_PER_DEG, st.aileron_right_outboard / RAD_PER_DEG
        outboard = (sides["dCloutboardailerons#1", "left"].value3(alpha_w, flaps_deg, left_out)
                    + sides["dCloutboardailerons#0", "right"].value3(alpha_w, flaps_deg, right_out))
        return inboard + outboard

    # ------------------------------------------------------------------ flags

    @staticmethod
    def _flags(st: AeroState, alpha_w: float, beta_deg: float, rho_alt: float) -> int:
        """The :class:`OutOfDatabase` bits (as an int) of this state."""
        f = 0
        if alpha_w < ALPHA_WING_RANGE_DEG[0]:
            f |= _ALPHA_LOW
        if alpha_w > ALPHA_WING_RANGE_DEG[1]:
            f |= _ALPHA_HIGH
        if abs(beta_deg) > BETA_MAX_DEG:
            f |= _BETA
        if st.mach > MACH_MAX:
            f |= _MACH
        if not DENSITY_ALTITUDE_RANGE_FT[0] <= rho_alt <= DENSITY_ALTITUDE_RANGE_FT[1]:
            f |= _ALTITUDE
        lo, hi = LIMITS_DEG["flaps"]
        if not lo <= st.flaps / RAD_PER_DEG <= hi:
            f |= _FLAPS
        surfaces = (st.elevator, st.stabilizer, st.rudder, st.aileron_left_inboard, st.aileron_right_inboard,
                    st.aileron_left_outboard, st.aileron_right_outboard)
        for x, (lo, hi) in zip(surfaces, _CONTROL_LIMITS, strict=True):
            if not lo <= x / RAD_PER_DEG <= hi:
                return f | _CONTROL
        for s, m in zip(st.spoilers, SPOILER_MAX_DEG, strict=True):
            if not 0.0 <= s / RAD_PER_DEG <= m:
                return f | _CONTROL
        return f


#: Tables the build-up reads (a database lacking any is rejected at load).
_REQUIRED_TABLES = (
    "CLalpha#0", "CLalpha#1", "CLalpha#2", "CLalpha#3", "dCLae#1", "dCLae#3", "dCLalphaae#1",
    "dCLalphaae#3", "dCLalphadot", "dCLqdot#0", "dCLqdot#1", "dCLnz#1", "dCLnz#3", "k_stab",
    "dCL_stabilizer", "CLde_inboard", "CLde_outboard", "dCLge", "dCLgear#0", "dCLgear#1",
    "dCLspoilers#12", "KBge", "KAge", "FspoilersGE", "kCD", "CD0", "CDmach", "dCDbeta",
    "dCD_stabilizer", "dCDgear#0", "dCDgear#1", "dCDge", "dCDrudder", "dCDsp#0", "dCDsp#1", "FD",
    "FyB", "dCybsideslip", "dCybaeroelastic", "Cyp#0", "Cyp#1", "Cyp#2", "Cyp#3", "Cyr#0", "Cyr#1",
    "CyRu", "CyRl", "CyRuaeroelastic", "CyRlaeroelastic", "Fbeta", "Clb#1", "Clb#3", "Clb#4", "Clb#5",
    "Clp#0", "Clp#1", "Clr", "dClraeroelastic", "ClspM", "dClsp1", "dClsp2", "KdAI", "Clinboardeffect",
    "dClinboardaeroelastic", "dCl_rera_inboard_aeroelastic", "dCloutboardailerons#0",
    "dCloutboardailerons#1", "dClRu", "dClRl", "dClRu_aeroelastic", "dClRl_aeroelastic", "Cmalpha",
    "dCmsideslip", "dCm_aeroelasticity#1", "dCm_aeroelasticity#3", "dCm_alphaae#1", "dCm_alphaae#3",
    "dCmrateaoa#0", "dCmrateaoa#1", "Cmq", "dCmdnz#1", "dCmdnz#3", "dCm_stabilizer#0",
    "dCm_stabilizer#1", "dCmgear#0", "dCmgear#1", "dCmge", "Fnbeta", "Cnb_alpha", "Cnb_aeroelastic",
    "Cnb_rate#0", "Cnb_rate#1", "Cnp#0", "Cnp#1", "Cnp#2", "Cnp#3", "Cnp#4", "Cnp#5", "Cnr#0", "Cnr#1",
    "Cnr#2", "CnspM", "FCnspoilersGE", "dCnsp1", "dCnsp2", "CnRu", "CnRl", "CnRuaeroelastic",
    "CnRlaeroelastic",
) + tuple(f"dCLspoilers#{i}" for i in range(12)) + tuple(
    f"dCnsp[{i}]" for i in (0, 1, 2, 3, 4, 7, 8, 9, 10, 11)) + ("dCLsp45[0]", "dCLsp45[1]", "dCLsp45[2]",
    "dCLsp_aeroelastic[0]", "dCLsp_aeroelastic[1]", "dCLsp_aeroelastic[2]")
