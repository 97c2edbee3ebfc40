# cython: boundscheck=False, wraparound=False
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
from array import array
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
from .state import AeroState, AeroTerms, OutOfDatabase, StateValues, values_of
from .tables import Axis, OutOfRange, SlotValues, Table, TablePlan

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
TERM_GROUPS: tuple[str, ...] = (
    "basic", "aeroelastic", "cg", "dynamic", "nz", "stabilizer", "elevator", "aileron",
    "spoiler", "rudder", "gear", "ground_effect",
)


# Typed copies of the constants the evaluation reads (C doubles when compiled, b747_build_up.pxd).
_DEG = RAD_PER_DEG
_FT = FT
_KNOT = KNOT
_RHO_SL = RHO_SL
_CBAR = CBAR_REF
_SPAN = B_REF
_CG_REF = CG_REF_FRAC
_GEAR_BELOW_CG_FT = GEAR_BELOW_CG_FT
_RUDDER_FULL_DEG = RUDDER_FULL_DEG
_GROUP_SHARE = GROUP_SHARE
_SPOILER_CD_FULL = FLIGHT_SPOILER_CD_FULL
_ALPHA_MIN, _ALPHA_MAX = ALPHA_WING_RANGE_DEG
_BETA_MAX = BETA_MAX_DEG
_MACH_MAX = MACH_MAX
_H_MIN, _H_MAX = DENSITY_ALTITUDE_RANGE_FT
_FLAPS_MIN, _FLAPS_MAX = LIMITS_DEG["flaps"]
_ELEVATOR_MIN, _ELEVATOR_MAX = LIMITS_DEG["elevator"]
_STABILIZER_MIN, _STABILIZER_MAX = LIMITS_DEG["stabilizer"]
_RUDDER_MIN, _RUDDER_MAX = LIMITS_DEG["rudder"]
_INBOARD_MIN, _INBOARD_MAX = LIMITS_DEG["aileron_inboard"]
_OUTBOARD_MIN, _OUTBOARD_MAX = LIMITS_DEG["aileron_outboard"]
_SPOILER_MAX = array("d", SPOILER_MAX_DEG)     #: per panel (0-based) [deg]
_CN_DA_FLAPS = array("d", CN_DA_FLAPS_DEG)
_CN_DA = array("d", CN_DA_PER_RAD)

#: Row offsets of the TERM_GROUPS rows in the term buffer (6 coefficients a row, COEFFICIENTS order).
(_BASIC, _AEROELASTIC, _CG, _DYNAMIC, _NZ, _STABILIZER, _ELEVATOR, _AILERON, _SPOILER, _RUDDER, _GEAR,
 _GROUND_EFFECT) = range(0, 6 * len(TERM_GROUPS), 6)
_N_TERMS = 6 * len(TERM_GROUPS)
_ZERO_TERMS = array("d", bytes(8 * _N_TERMS))
#: Plan phases: everything known from the state, then the tables on CL* (the lift build-up's result).
EARLY, LATE = 0, 1

_ALPHA_LOW, _ALPHA_HIGH, _BETA, _MACH, _ALTITUDE, _FLAPS, _CONTROL = (
    int(OutOfDatabase.ALPHA_LOW), int(OutOfDatabase.ALPHA_HIGH), int(OutOfDatabase.BETA),
    int(OutOfDatabase.MACH), int(OutOfDatabase.ALTITUDE), int(OutOfDatabase.FLAPS),
    int(OutOfDatabase.CONTROL))


def density_altitude_ft(rho: float) -> float:
    """ISA density altitude [ft] of density rho [kg/m3] (troposphere and lower stratosphere)."""
    rho_11km = 0.363918  # ISA density at 11 km
    if rho >= rho_11km:
        h = 44330.77 * (1.0 - (rho / RHO_SL) ** (1.0 / 4.2558797))
    else:
        h = 11000.0 + AIR_GAS_CONSTANT * 216.65 / STANDARD_GRAVITY * math.log(rho_11km / rho)
    return h / FT


def _interp(x: float, xs: array, ys: array) -> float:
    """Piecewise-linear interpolation held at the ends (``np.interp`` in float math)."""
    n = len(xs) - 1
    if x <= xs[0]:
        return ys[0]
    if x >= xs[n]:
        return ys[n]
    j = 0
    while xs[j + 1] <= x:     # bisect_right - 1 on the breakpoints
        j += 1
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    return slope * (x - xs[j]) + ys[j]


class B747Original:
    """The baseline B-747 build-up (eqs 3.7-3.12) on the database written by ``import_b747``.

    ``policy`` is the alpha/beta envelope behaviour (HOLD or EXTRAPOLATE; CLIP_FLAG
    behaves like HOLD and marks the tables). ``cg_frac_mac`` is the CG position as a
    fraction of the MAC (eq. 3.9 term CL (x_cg - 0.25)); it can be changed later.
    ``alpha_offset_deg`` is alpha_wing - alpha_FRL for the table index (2 deg, see module
    doc); ``rudder_drag_scale`` multiplies the doubtful graph 3.0-19 rudder drag.

    The tables are one :class:`~.tables.TablePlan`: each table key has a fixed slot of its value
    buffer (:data:`TABLE_KEYS`, constants ``S_<key>``), each axis variable a slot of its variable
    buffer (:data:`VARIABLES`, ``V_<variable>``); :attr:`values` and :attr:`variables` are
    read-only name views of the two buffers (figures, tests). Compiled, an extension type with C
    fields (b747_build_up.pxd).
    """

    def __init__(self, database_path: Path, policy: OutOfRange = OutOfRange.HOLD, *,
                 cg_frac_mac: float = CG_REF_FRAC, alpha_offset_deg: float = ALPHA_OFFSET_DEG,
                 rudder_drag_scale: float = 1.0) -> None:
        self.policy = OutOfRange(policy)
        self._extrapolate = self.policy == OutOfRange.EXTRAPOLATE
        #: Factor on the graph 3.0-19 rudder drag (1 = as digitised; its magnitude is doubtful,
        #: docs/aero_b747.md "Doubts about the digitisation").
        self.rudder_drag_scale = float(rudder_drag_scale)
        self.cg_frac_mac = float(cg_frac_mac)
        self.alpha_offset_deg = float(alpha_offset_deg)
        tables, self.metadata = load_b747_tables(database_path)
        missing = [k for k in _REQUIRED_TABLES if k not in tables]
        if missing:
            raise ValueError(f"B-747 database ({self.metadata.get('database')}) lacks tables {missing}")
        #: the digitised tables as loaded (key -> table with its variables and breakpoints)
        self.source_tables = tables
        self.graphs = {k: t.graph for k, t in tables.items()}
        self._groups: list[tuple[Table, list[str], list[str], int]] = []
        self._build(tables)
        self._buffers = _Buffers()
        self._state_values = StateValues()   # the state's fields, read once per evaluation

    # ------------------------------------------------------------------ setup

    def _variable_of(self, key: str, var: str) -> str:
        """Per-panel spoiler tables read their own panel's deflection."""
        if var != "spoiler_deg":
            return var
        index = int(key.split("#")[1]) if key.startswith("dCLspoilers#") else int(key[key.index("[") + 1:
                                                                                      len(key) - 1])
        return f"spoiler_{index + 1}_deg"

    def _policy_of(self, var: str) -> OutOfRange:
        return self.policy if var in ENVELOPE_VARIABLES else OutOfRange.HOLD

    def _build(self, tables) -> None:
        """Stack the tables on the same variables into one table per variable set, into one plan.

        Tables on the same variables are resampled onto the union of their breakpoints. This is
        exact: a multilinear interpolant restricted to a refined grid is reproduced by multilinear
        interpolation on that grid, and points outside a table's own range are filled with its own
        out-of-range rule (hold, or the linear continuation of its edge cell, which the union
        table's edge cell then continues). One located axis per variable and breakpoint vector
        then serves every table.
        """
        by_variables: dict[tuple[str, ...], list[tuple[str, Table, list[int]]]] = {}
        single: dict[str, Table] = {}
        for key, t in tables.items():
            own_axes = [Axis(v, bp) for v, bp in zip(t.variables, t.breakpoints, strict=True)]
            pol = [self._policy_of(v) for v in t.variables]
            own = Table(key, own_axes, t.data[..., None], pol, (key,))
            if key in PER_SIDE_TABLES:
                single[key] = own
                continue
            variables = [self._variable_of(key, v) for v in t.variables]
            unknown = [v for v in variables if v not in VARIABLES]
            if unknown:
                raise ValueError(f"B-747 database ({self.metadata.get('database')}): table '{key}' reads "
                                 f"unknown variables {unknown}")
            order = sorted(range(len(variables)), key=lambda k: variables[k])
            by_variables.setdefault(tuple(variables[k] for k in order), []).append((key, own, order))
        slot_of = {k: i for i, k in enumerate(TABLE_KEYS + SIDE_KEYS)}
        extra = [k for members in by_variables.values() for k, _, _ in members if k not in slot_of]
        slot_of.update({k: len(slot_of) + i for i, k in enumerate(extra)})   # stored, not read here
        plan = TablePlan(VARIABLES, len(slot_of))
        var_of = {v: i for i, v in enumerate(VARIABLES)}
        for variables, members in by_variables.items():
            union = [np.unique(np.concatenate([own.axes[order[d]].breakpoints for _, own, order in members]))
                     for d in range(len(variables))]
            axes = [Axis(v, bp) for v, bp in zip(variables, union, strict=True)]
            mesh = np.meshgrid(*union, indexing="ij")
            stacked = []
            for _, own, order in members:
                inverse = [order.index(k) for k in range(len(order))]   # own axis k <- union dim
                stacked.append(own.lookup_points(*[mesh[inverse[k]] for k in range(len(order))]))
            keys = [key for key, _, _ in members]
            pol = [self._policy_of(v) for v in variables]
            table = Table("+".join(keys), axes, np.stack(stacked, axis=-1), pol, keys)
            phase = LATE if any(v in LATE_VARIABLES for v in variables) else EARLY
            plan.add_group(table, [var_of[v] for v in variables], [slot_of[k] for k in keys], phase)
            self._groups.append((table, list(variables), keys, phase))
        sides = (("KdAI", "left", ("aileron_left_inboard_deg",)),
                 ("KdAI", "right", ("aileron_right_inboard_deg",)),
                 ("dCloutboardailerons#1", "left", ("alpha_wing_deg", "flaps_deg",
                                                    "aileron_left_outboard_deg")),
                 ("dCloutboardailerons#0", "right", ("alpha_wing_deg", "flaps_deg",
                                                     "aileron_right_outboard_deg")))
        for key, side, variables in sides:
            plan.add_group(single[key], [var_of[v] for v in variables], [slot_of[f"{key}:{side}"]], EARLY)
        plan.finish()
        self._plan = plan
        self._group_keys = [keys for _, _, keys, _ in self._groups]   # the plan's first tables
        self._values: dict[str, float] = {}
        #: last evaluation: the per-side tables by SIDE_KEYS (read-only view of the value buffer)
        self.side_values = SlotValues(plan.values, {k: slot_of[k] for k in SIDE_KEYS})
        #: last evaluation: axis variable -> value (read-only view of the variable buffer)
        self.variables = SlotValues(plan.variables, var_of)

    @property
    def values(self) -> dict[str, float]:
        """Last evaluation: table key -> value, as a dict brought up to date from the value buffer
        on each read (tables looked up since the last read only); the build-up itself reads the
        buffer by slot (:attr:`value_buffer`, ``S_<key>``)."""
        self._plan.fill_dict(self._values, self._group_keys)
        return self._values

    @property
    def value_buffer(self) -> array:
        """The value buffer of the last evaluation (float64; slot ``S_<key>`` holds table ``key``)."""
        return self._plan.values

    @property
    def term_buffer(self):
        """The term buffer of the last evaluation (float64; the :data:`TERM_GROUPS` rows of 6,
        stability axes, row-major)."""
        return self._buffers.terms

    # ------------------------------------------------------------------ evaluation

    def evaluate_buffers(self, state: AeroState) -> int:
        """Eqs 3.7-3.12 of ``state`` (validated by the caller) into :attr:`term_buffer` and the table
        values into :attr:`value_buffer`, no lists or dicts built; returns the flags."""
        return _evaluate(self._plan, self._buffers, values_of(state, self._state_values),
                         self.alpha_offset_deg, self.cg_frac_mac, self.rudder_drag_scale, self._extrapolate)

    def coefficients(self, state: AeroState) -> AeroTerms:
        """Stability-axis CL CD CY Cl Cm Cn of eqs 3.7-3.12 with their breakdown and flags."""
        terms, total, flags = self.build_up(state)
        return AeroTerms(total=np.array(total), terms=dict(zip(TERM_GROUPS, [np.array(t) for t in terms],
                                                               strict=True)), flags=flags)

    def breakdown_rows(self, state: AeroState) -> tuple[list[list[float]], list[float], int]:
        """The breakdown rows of :data:`upset_aero.variants.GROUPS` (basic,
        dynamic, controls, elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, other, cg),
        the total and the flags, as plain floats (the fast path of the model's hot loop)."""
        state.validate()
        flags = self._evaluate_state(state)
        return _breakdown_rows(self._buffers), _total(self._buffers), flags

    def breakdown_into(self, state: AeroState, breakdown: np.ndarray, coefficients: np.ndarray) -> int:
        """:meth:`breakdown_rows` written into ``breakdown`` (C-contiguous float64, 12 x 6, the
        :data:`upset_aero.variants.GROUPS` rows) and ``coefficients`` (float64, 6: the total);
        returns the flags. The same values, without building Python lists."""
        state.validate()
        flags = self._evaluate_state(state)
        _breakdown_into(self._buffers, breakdown.reshape(-1), coefficients)
        return flags

    def build_up(self, state: AeroState, validate: bool = True) -> tuple[list[list[float]], list[float], int]:
        """Eqs 3.7-3.12 in float math: the :data:`TERM_GROUPS` rows, the total and the flags
        (``validate=False``: the caller has checked the state already)."""
        if validate:
            state.validate()
        flags = self._evaluate_state(state)
        return _term_rows(self._buffers), _total(self._buffers), flags

    def _evaluate_state(self, state: AeroState) -> int:
        """The TERM_GROUPS rows of ``state`` into the term buffer; returns the flags."""
        return _evaluate(self._plan, self._buffers, values_of(state, self._state_values),
                         self.alpha_offset_deg, self.cg_frac_mac, self.rudder_drag_scale, self._extrapolate)


class _Buffers:
    """The evaluation's own float64 buffers: the term rows and the spoiler deflections."""

    def __init__(self) -> None:
        self.terms = array("d", bytes(8 * _N_TERMS))    #: TERM_GROUPS rows, 6 coefficients each
        self.spoilers_deg = array("d", bytes(8 * 12))   #: panels 1-12 [deg]


def _term_rows(b: _Buffers) -> list[list[float]]:
    """The TERM_GROUPS rows of the term buffer as lists of floats."""
    t = b.terms
    return [[t[r], t[r + 1], t[r + 2], t[r + 3], t[r + 4], t[r + 5]] for r in range(0, _N_TERMS, 6)]


def _total(b: _Buffers) -> list[float]:
    """Each coefficient summed over the TERM_GROUPS rows, from 0.0, in row order."""
    t = b.terms
    total = []
    for c in range(6):
        acc = 0.0
        for r in range(0, _N_TERMS, 6):
            acc += t[r + c]
        total.append(acc)
    return total


def _breakdown_rows(b: _Buffers) -> list[list[float]]:
    """The rows of ``variants.GROUPS`` from the term buffer: other = aeroelastic + nz + ground effect,
    controls = elevator + stabilizer + aileron + spoiler + rudder + 0.0 (flaps) + gear."""
    t = b.terms
    basic, dynamic, elevator, stabilizer, aileron, spoiler, rudder, gear, other, controls, cg = (
        [], [], [], [], [], [], [], [], [], [], [])
    for c in range(6):
        basic.append(t[_BASIC + c])
        dynamic.append(t[_DYNAMIC + c])
        elevator.append(t[_ELEVATOR + c])
        stabilizer.append(t[_STABILIZER + c])
        aileron.append(t[_AILERON + c])
        spoiler.append(t[_SPOILER + c])
        rudder.append(t[_RUDDER + c])
        gear.append(t[_GEAR + c])
        cg.append(t[_CG + c])
        other.append(t[_AEROELASTIC + c] + t[_NZ + c] + t[_GROUND_EFFECT + c])
        controls.append(t[_ELEVATOR + c] + t[_STABILIZER + c] + t[_AILERON + c] + t[_SPOILER + c]
                        + t[_RUDDER + c] + 0.0 + t[_GEAR + c])
    return [basic, dynamic, controls, elevator, stabilizer, aileron, spoiler, rudder, [0.0] * 6, gear, other,
            cg]


def _breakdown_into(b: _Buffers, out: np.ndarray, total: np.ndarray) -> None:
    """:func:`_breakdown_rows` (row-major into ``out``, 72 floats) and :func:`_total` into ``total``."""
    t = b.terms
    for c in range(6):
        out[c] = t[_BASIC + c]
        out[6 + c] = t[_DYNAMIC + c]
        out[12 + c] = (t[_ELEVATOR + c] + t[_STABILIZER + c] + t[_AILERON + c] + t[_SPOILER + c]
                       + t[_RUDDER + c] + 0.0 + t[_GEAR + c])
        out[18 + c] = t[_ELEVATOR + c]
        out[24 + c] = t[_STABILIZER + c]
        out[30 + c] = t[_AILERON + c]
        out[36 + c] = t[_SPOILER + c]
        out[42 + c] = t[_RUDDER + c]
        out[48 + c] = 0.0
        out[54 + c] = t[_GEAR + c]
        out[60 + c] = t[_AEROELASTIC + c] + t[_NZ + c] + t[_GROUND_EFFECT + c]
        out[66 + c] = t[_CG + c]
        acc = 0.0
        for r in range(0, _N_TERMS, 6):
            acc += t[r + c]
        total[c] = acc


def _evaluate(plan: TablePlan, b: _Buffers, st: AeroState, alpha_offset_deg: float,
              cg_frac_mac: float, rudder_drag_scale: float, extrapolate: bool) -> int:
    """Eqs 3.7-3.12 of state ``st`` into the term buffer (TERM_GROUPS rows, zeroed here): the
    plan's variables from the state, its two phases, the equations on the value buffer; the
    spoiler buffer receives the deflections [deg]. Returns the :class:`OutOfDatabase` bits."""
    t = b.terms
    sp = b.spoilers_deg
    alpha = st.alpha
    v_tas = st.V_tas
    rho = st.rho
    mach = st.mach
    gear = st.gear
    spoilers = st.spoilers
    alpha_w = alpha / _DEG + alpha_offset_deg
    beta_deg = st.beta / _DEG
    flaps_deg = st.flaps / _DEG
    rho_alt = density_altitude_ft(rho)
    left_in = st.aileron_left_inboard / _DEG
    right_in = st.aileron_right_inboard / _DEG
    left_out = st.aileron_left_outboard / _DEG
    right_out = st.aileron_right_outboard / _DEG
    x = plan.variables
    any_spoiler = False
    for i in range(12):
        s = spoilers[i]
        if s != 0.0:
            any_spoiler = True
        sp[i] = s / _DEG
        x[V_spoiler_1_deg + i] = sp[i]
    x[V_alpha_wing_deg] = alpha_w
    x[V_beta_deg] = beta_deg
    x[V_flaps_deg] = flaps_deg
    x[V_mach] = mach
    x[V_density_altitude_ft] = rho_alt
    x[V_ve_kts] = v_tas * math.sqrt(rho / _RHO_SL) / _KNOT
    x[V_cg_percent_mac] = 100.0 * cg_frac_mac
    x[V_h_gear_ft] = st.altitude / _FT - _GEAR_BELOW_CG_FT
    x[V_rudder_deg] = st.rudder / _DEG
    x[V_aileron_left_inboard_deg] = left_in
    x[V_aileron_right_inboard_deg] = right_in
    x[V_aileron_left_outboard_deg] = left_out
    x[V_aileron_right_outboard_deg] = right_out
    # alpha and beta as multipliers (aeroelastic slope terms, beta derivatives): held at the
    # envelope with the tables in the hold variant, so the whole coefficient holds its value
    if extrapolate:
        alpha_m = alpha_w
        beta_m = beta_deg
    else:
        alpha_m = min(max(alpha_w, _ALPHA_MIN), _ALPHA_MAX)
        beta_m = min(max(beta_deg, -_BETA_MAX), _BETA_MAX)
    plan.run(EARLY)
    v = plan.values
    t[:] = _ZERO_TERMS

    ci2v = _CBAR / (2.0 * v_tas)          # [s]
    bi2v = _SPAN / (2.0 * v_tas)          # [s]
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    p_s, r_s = body_to_stability_rates(st.p, st.r, ca, sa)   # stability-axis rates
    q = st.q
    nz = st.nz
    alpha_dot = st.alpha_dot
    stab_deg = st.stabilizer / _DEG
    elev_deg = st.elevator / _DEG
    dn = v[S_CLalpha_0]                    # flaps-down / flaps-up switches
    up = v[S_CLalpha_2]
    k_rudder = (st.rudder / _DEG) / _RUDDER_FULL_DEG
    ge_kb = v[S_KBge]
    ge_ka = v[S_KAge]
    f_cl_sp_ge = 1.0 + v[S_FspoilersGE] * ge_kb          # graph 5.0-29
    dcg = cg_frac_mac - _CG_REF

    # ---------------- lift, eq 3.7
    t[_BASIC] += (dn * v[S_CLalpha_1] + up * v[S_CLalpha_3])                  # 2.0-7 / 2.0-8
    t[_AEROELASTIC] += (dn * v[S_dCLae_1] + up * v[S_dCLae_3]                 # 2.0-9 / 2.0-10
                        + (dn * v[S_dCLalphaae_1] + up * v[S_dCLalphaae_3]) * alpha_m)  # 2.0-11 / 2.0-12
    t[_DYNAMIC] += (v[S_dCLalphadot] * ci2v * alpha_dot                       # 2.0-13
                    + v[S_dCLqdot_0] * v[S_dCLqdot_1] * ci2v * q)               # 2.0-14
    t[_NZ] += ((dn * v[S_dCLnz_1] + up * v[S_dCLnz_3]) * nz)                  # 2.0-15 / 2.0-16
    cl_star = t[_BASIC] + t[_AEROELASTIC] + t[_DYNAMIC] + t[_NZ]
    t[_STABILIZER] += (v[S_k_stab] * v[S_dCL_stabilizer] * stab_deg)          # 4.0-19, 2.0-17
    t[_ELEVATOR] += ((v[S_CLde_inboard] + v[S_CLde_outboard]) * v[S_k_stab] * elev_deg)  # 2.0-18/19
    t[_GROUND_EFFECT] += (ge_kb * v[S_dCLge])                                 # 19.0-3, 2.0-32
    t[_GEAR] += (gear * v[S_dCLgear_0] * v[S_dCLgear_1])                      # 2.0-29, 2.0-30
    t[_SPOILER] += (_spoiler_lift(v) * v[S_dCLspoilers_12] * f_cl_sp_ge)      # 2.0-20..26

    # ---------------- drag, eq 3.8 (K = 0 flaps up, 1 flaps extended)
    x[V_CL_star] = cl_star
    plan.run(LATE)
    k_flap = v[S_kCD]
    t[_BASIC + 1] += (k_flap * v[S_CD0] + (1.0 - k_flap) * v[S_CDmach])       # 3.0-5 / 3.0-8,9
    t[_BASIC + 1] += (v[S_dCDbeta])                                           # 3.0-19
    t[_STABILIZER + 1] += (k_flap * v[S_dCD_stabilizer] * stab_deg)           # 3.0-6, 3.0-7
    t[_SPOILER + 1] += (_spoiler_drag(v, sp, any_spoiler, alpha_m))           # 3.0-12, 3.0-14
    t[_GEAR + 1] += (gear * v[S_dCDgear_0] * v[S_dCDgear_1])                  # 3.0-15, 3.0-16
    t[_GROUND_EFFECT + 1] += (ge_ka * v[S_dCDge])                             # 3.0-17, 3.0-18
    t[_RUDDER + 1] += (rudder_drag_scale * v[S_dCDrudder])                    # 3.0-19

    # ---------------- side force, eq 3.12
    f_cy_ge = 1.0 + ge_kb * v[S_FyB]                                              # 7.0-6
    cy_beta_per_deg = (v[S_dCybsideslip] * v[S_dCybaeroelastic] - 0.002 * gear) * f_cy_ge  # 7.0-5
    t[_BASIC + 2] += (cy_beta_per_deg * beta_m)
    t[_DYNAMIC + 2] += (bi2v * p_s * (v[S_Cyp_0] * v[S_Cyp_1] + v[S_Cyp_2] * v[S_Cyp_3])  # 7.0-7
                        + bi2v * r_s * v[S_Cyr_0] * v[S_Cyr_1])                  # 7.0-8, 7.0-9
    cy_rudder = k_rudder * (v[S_CyRu] * v[S_CyRuaeroelastic] + v[S_CyRl] * v[S_CyRlaeroelastic])
    t[_RUDDER + 2] += (cy_rudder)                                             # 7.0-13..15

    # ---------------- rolling moment, eq 3.10
    f_beta_ge = 1.0 + v[S_Fbeta] * ge_kb                                          # 5.0-11
    cl_beta_per_deg = ((dn * v[S_Clb_1] + up * v[S_Clb_3]) * v[S_Clb_4] * v[S_Clb_5]  # 5.0-7..10
                       - 0.0003 * gear) * f_beta_ge
    t[_BASIC + 3] += (cl_beta_per_deg * beta_m)
    t[_DYNAMIC + 3] += (v[S_Clp_0] * v[S_Clp_1] * p_s * bi2v                  # 5.0-12, 5.0-13
                        + v[S_Clr] * v[S_dClraeroelastic] * r_s * bi2v)          # 5.0-14, 5.0-15
    t[_SPOILER + 3] += (_spoiler_roll(v, sp, any_spoiler) * v[S_ClspM] * f_cl_sp_ge)  # 5.0-17, 18, 29
    t[_AILERON + 3] += (_aileron_roll(v) * f_cl_sp_ge)                        # 5.0-22..27
    t[_RUDDER + 3] += (k_rudder * (v[S_dClRu] * v[S_dClRu_aeroelastic]
                                   + v[S_dClRl] * v[S_dClRl_aeroelastic]))

    # ---------------- pitching moment, eq 3.9 (D6-30643 data about 25 % MAC)
    t[_BASIC + 4] += (v[S_Cmalpha] + v[S_dCmsideslip])                        # 4.0-8,9 / 4.0-36
    t[_AEROELASTIC + 4] += (dn * v[S_dCm_aeroelasticity_1] + up * v[S_dCm_aeroelasticity_3]  # 4.0-11/12
                            + (dn * v[S_dCm_alphaae_1] + up * v[S_dCm_alphaae_3]) * alpha_m)  # 4.0-13/14
    t[_DYNAMIC + 4] += (v[S_dCmrateaoa_0] * v[S_dCmrateaoa_1] * ci2v * alpha_dot  # 4.0-15
                        + v[S_Cmq] * ci2v * q)                                   # 4.0-16
    t[_NZ + 4] += ((dn * v[S_dCmdnz_1] + up * v[S_dCmdnz_3]) * nz)            # 4.0-17 / 4.0-18
    t[_STABILIZER + 4] += (stab_deg * v[S_dCm_stabilizer_0] * v[S_dCm_stabilizer_1])  # 4.0-20, 4.0-19
    t[_ELEVATOR + 4] += (elev_deg * v[S_k_stab] * (v[S_Cmde_inboard] + v[S_Cmde_outboard]))  # 4.0-21/22
    t[_GEAR + 4] += (gear * v[S_dCmgear_0] * v[S_dCmgear_1])                  # 4.0-33, 4.0-34
    t[_GROUND_EFFECT + 4] += (ge_kb * v[S_dCmge])                             # 19.0-9

    # ---------------- yawing moment, eq 3.11
    f_cn_ge = 1.0 + ge_kb * v[S_Fnbeta]                                           # 6.0-7
    arm_lat = dcg * _CBAR / _SPAN          # CG shift of the side force, as in the D6 build-up
    t[_BASIC + 5] += (beta_m * (v[S_Cnb_alpha] * v[S_Cnb_aeroelastic] * f_cn_ge  # 6.0-6
                                + cy_beta_per_deg * arm_lat))
    t[_DYNAMIC + 5] += (v[S_Cnb_rate_0] * v[S_Cnb_rate_1] * st.beta_dot * bi2v  # 6.0-8
                        + (v[S_Cnp_0] * v[S_Cnp_1] + v[S_Cnp_2] * v[S_Cnp_3]
                           + v[S_Cnp_4] * v[S_Cnp_5]) * p_s * bi2v              # 6.0-9
                        + v[S_Cnr_0] * v[S_Cnr_1] * v[S_Cnr_2] * r_s * bi2v)    # 6.0-10
    t[_SPOILER + 5] += (_spoiler_yaw(v) * v[S_CnspM] * (1.0 + v[S_FCnspoilersGE] * ge_kb))
    t[_AILERON + 5] += (_interp(flaps_deg, _CN_DA_FLAPS, _CN_DA)              # CR-2144 (missing)
                        * (st.aileron_left_inboard - st.aileron_right_inboard))
    t[_RUDDER + 5] += (k_rudder * (v[S_CnRu] * v[S_CnRuaeroelastic] + v[S_CnRl] * v[S_CnRlaeroelastic])
                       + cy_rudder * arm_lat)                                    # 6.0-19..21

    # ---------------- CG term of eq 3.9: CL (x_cg - 0.25)
    cl_total = 0.0
    for i in range(0, _N_TERMS, 6):
        cl_total += t[i]
    t[_CG + 4] += (cl_total * dcg)
    return _flags(st, alpha_w, beta_deg, rho_alt, sp)


# ------------------------------------------------------------------ spoilers and ailerons

def _spoiler_lift(v: array) -> float:
    """Sum of the panel lift increments before the Mach and ground factors (graphs 2.0-20..26);
    ``v`` is the value buffer (``dCLspoilers#k``: deflection fraction of panel k + 1)."""
    tip = 0.5 * v[S_dCLsp45_0] * v[S_dCLsp_aeroelastic_2]
    mid = v[S_dCLsp45_1] * v[S_dCLsp_aeroelastic_1]
    single = v[S_dCLsp45_0] * v[S_dCLsp_aeroelastic_0]
    ground = v[S_dCLsp45_2] * v[S_dCLsp_aeroelastic_0]
    t0 = S_dCLspoilers_0
    return ((v[t0] + v[t0 + 11]) * tip + (v[t0 + 1] + v[t0 + 2] + v[t0 + 3] + v[t0 + 8] + v[t0 + 9]
                                          + v[t0 + 10]) / 3.0 * mid
            + (v[t0 + 4] + v[t0 + 7]) * single + (v[t0 + 5] + v[t0 + 6]) / 2.0 * ground)


def _spoiler_drag(v: array, sp_deg: array, any_spoiler: bool, alpha_w: float) -> float:
    """Ground-spoiler drag (graph 3.0-12, 3.0-14) plus the flight-spoiler peer value (``sp_deg``: the
    twelve panel deflections [deg]; ``alpha_w`` [deg]: the wing angle of attack as the multiplier)."""
    if not any_spoiler:     # all panels at 0: every term below is exactly 0.0
        return 0.0
    ground = (v[S_dCDsp_0] + v[S_dCDsp_1] * (alpha_w - 4.0)) * (sp_deg[5] + sp_deg[6]) / 40.0
    fd_kb = v[S_FD] * v[S_KBge]
    total = 0.0
    for i in range(12):
        total += sp_deg[i]
    cd = ground * (1.0 + fd_kb) + 0.05 * fd_kb * total / (45.0 * 12.0)
    frac = 0.0
    for i in range(12):
        if i != 5 and i != 6:      # the flight panels 1-5, 8-12
            m = _SPOILER_MAX[i]
            frac += min(max(sp_deg[i], 0.0), m) / m
    return cd + _SPOILER_CD_FULL * frac / 10.0


def _spoiler_roll(v: array, sp_deg: array, any_spoiler: bool) -> float:
    """Panel rolling moments (graph 5.0-17: per 45 deg, left panels negative; panels 1, 5, 8, 12
    on the single-panel curve, the others a third of the group curve)."""
    if not any_spoiler:              # all panels at 0: the sum is exactly 0.0
        return 0.0
    single = v[S_dClsp1]
    group = _GROUP_SHARE * v[S_dClsp2]
    total = 0.0
    for i in range(12):
        if i != 5 and i != 6:
            side = -1.0 if i < 5 else 1.0
            total += side * (single if (i == 0 or i == 4 or i == 7 or i == 11) else group) * sp_deg[i] / 45.0
    return total


def _spoiler_yaw(v: array) -> float:
    """Panel yawing moments (graphs 6.0-11, 6.0-12: left panels negative); the ten ``dCnsp`` slots
    are panels 1-5, 8-12 in order, 1, 5, 8, 12 on the single-panel curve."""
    single = v[S_dCnsp1]
    group = _GROUP_SHARE * v[S_dCnsp2]
    total = 0.0
    for k in range(10):
        side = -1.0 if k < 5 else 1.0
        total += side * (single if (k == 0 or k == 4 or k == 5 or k == 9) else group) * v[S_dCnsp_0 + k]
    return total


def _aileron_roll(v: array) -> float:
    """Inboard (graphs 5.0-22..25) plus outboard (5.0-26, 27) aileron rolling moment.

    Signs (ICD, TE down positive): a left aileron down rolls right (Cl > 0). The inboard
    effectiveness KdAI is odd, so the pair gives (KdAI(dL) - KdAI(dR)) times the per-aileron
    effect; the D6 build-up's factor 2 is that sum for antisymmetric deflection. Graph 5.0-27
    gives |Cl| 0.015 at 25 deg TE up and 0.008 at 15 deg TE down per outboard aileron
    (thesis Table 3.1 range -25/+15); the digitisation lists the curves with the left/right
    labels of its own sign convention, so table #1 is the left and #0 the right aileron here.
    """
    inboard = ((v[S_KdAI_left] - v[S_KdAI_right])
               * v[S_Clinboardeffect] * v[S_dClinboardaeroelastic] * v[S_dCl_rera_inboard_aeroelastic])
    outboard = v[S_dCloutboardailerons_1_left] + v[S_dCloutboardailerons_0_right]
    return inboard + outboard


# ------------------------------------------------------------------ flags

def _outside(x_deg: float, lo: float, hi: float) -> bool:
    return not lo <= x_deg <= hi


def _flags(st: AeroState, alpha_w: float, beta_deg: float, rho_alt: float, sp_deg: array) -> int:
    """The :class:`OutOfDatabase` bits (as an int) of this state (``sp_deg``: spoilers [deg])."""
    f = 0
    if alpha_w < _ALPHA_MIN:
        f |= _ALPHA_LOW
    if alpha_w > _ALPHA_MAX:
        f |= _ALPHA_HIGH
    if abs(beta_deg) > _BETA_MAX:
        f |= _BETA
    if st.mach > _MACH_MAX:
        f |= _MACH
    if _outside(rho_alt, _H_MIN, _H_MAX):
        f |= _ALTITUDE
    if _outside(st.flaps / _DEG, _FLAPS_MIN, _FLAPS_MAX):
        f |= _FLAPS
    if (_outside(st.elevator / _DEG, _ELEVATOR_MIN, _ELEVATOR_MAX)
            or _outside(st.stabilizer / _DEG, _STABILIZER_MIN, _STABILIZER_MAX)
            or _outside(st.rudder / _DEG, _RUDDER_MIN, _RUDDER_MAX)
            or _outside(st.aileron_left_inboard / _DEG, _INBOARD_MIN, _INBOARD_MAX)
            or _outside(st.aileron_right_inboard / _DEG, _INBOARD_MIN, _INBOARD_MAX)
            or _outside(st.aileron_left_outboard / _DEG, _OUTBOARD_MIN, _OUTBOARD_MAX)
            or _outside(st.aileron_right_outboard / _DEG, _OUTBOARD_MIN, _OUTBOARD_MAX)):
        return f | _CONTROL
    for i in range(12):
        if _outside(sp_deg[i], 0.0, _SPOILER_MAX[i]):
            return f | _CONTROL
    return f


#: Table keys the build-up reads, in the order of their slots in the value buffer
#: (``TablePlan.values``); a database lacking any is rejected at load. The spoiler panel tables
#: (``dCLspoilers#0..11``, ``dCnsp[...]``) take consecutive slots.
TABLE_KEYS: tuple[str, ...] = (
    "CLalpha#0", "CLalpha#1", "CLalpha#2", "CLalpha#3", "dCLae#1", "dCLae#3", "dCLalphaae#1",
    "dCLalphaae#3", "dCLalphadot", "dCLqdot#0", "dCLqdot#1", "dCLnz#1", "dCLnz#3", "k_stab",
    "dCL_stabilizer", "CLde_inboard", "CLde_outboard", "Cmde_inboard", "Cmde_outboard", "dCLge",
    "dCLgear#0", "dCLgear#1", "dCLspoilers#12", "KBge", "KAge", "FspoilersGE", "kCD", "CD0", "CDmach",
    "dCDbeta", "dCD_stabilizer", "dCDgear#0", "dCDgear#1", "dCDge", "dCDrudder", "dCDsp#0", "dCDsp#1", "FD",
    "FyB", "dCybsideslip", "dCybaeroelastic", "Cyp#0", "Cyp#1", "Cyp#2", "Cyp#3", "Cyr#0", "Cyr#1", "CyRu",
    "CyRl", "CyRuaeroelastic", "CyRlaeroelastic", "Fbeta", "Clb#1", "Clb#3", "Clb#4", "Clb#5", "Clp#0",
    "Clp#1", "Clr", "dClraeroelastic", "ClspM", "dClsp1", "dClsp2", "Clinboardeffect",
    "dClinboardaeroelastic", "dCl_rera_inboard_aeroelastic", "dClRu", "dClRl", "dClRu_aeroelastic",
    "dClRl_aeroelastic", "Cmalpha", "dCmsideslip", "dCm_aeroelasticity#1", "dCm_aeroelasticity#3",
    "dCm_alphaae#1", "dCm_alphaae#3", "dCmrateaoa#0", "dCmrateaoa#1", "Cmq", "dCmdnz#1", "dCmdnz#3",
    "dCm_stabilizer#0", "dCm_stabilizer#1", "dCmgear#0", "dCmgear#1", "dCmge", "Fnbeta", "Cnb_alpha",
    "Cnb_aeroelastic", "Cnb_rate#0", "Cnb_rate#1", "Cnp#0", "Cnp#1", "Cnp#2", "Cnp#3", "Cnp#4", "Cnp#5",
    "Cnr#0", "Cnr#1", "Cnr#2", "CnspM", "FCnspoilersGE", "dCnsp1", "dCnsp2", "CnRu", "CnRl",
    "CnRuaeroelastic", "CnRlaeroelastic", "dCLspoilers#0", "dCLspoilers#1", "dCLspoilers#2",
    "dCLspoilers#3", "dCLspoilers#4", "dCLspoilers#5", "dCLspoilers#6", "dCLspoilers#7", "dCLspoilers#8",
    "dCLspoilers#9", "dCLspoilers#10", "dCLspoilers#11", "dCnsp[0]", "dCnsp[1]", "dCnsp[2]", "dCnsp[3]",
    "dCnsp[4]", "dCnsp[7]", "dCnsp[8]", "dCnsp[9]", "dCnsp[10]", "dCnsp[11]", "dCLsp45[0]", "dCLsp45[1]",
    "dCLsp45[2]", "dCLsp_aeroelastic[0]", "dCLsp_aeroelastic[1]", "dCLsp_aeroelastic[2]",
)
#: Slots after TABLE_KEYS: the per-side tables (key:side), looked up with each side"s deflection.
SIDE_KEYS: tuple[str, ...] = ("KdAI:left", "KdAI:right", "dCloutboardailerons#1:left",
                              "dCloutboardailerons#0:right")
#: Variables the tables are read with, in the order of their slots in ``TablePlan.variables``
#: (spoiler panels consecutive); the per-panel spoiler tables read ``spoiler_<panel>_deg``.
VARIABLES: tuple[str, ...] = (
    "alpha_wing_deg", "beta_deg", "flaps_deg", "mach", "density_altitude_ft", "ve_kts", "cg_percent_mac",
    "h_gear_ft", "rudder_deg", "CL_star", "aileron_left_inboard_deg", "aileron_right_inboard_deg",
    "aileron_left_outboard_deg", "aileron_right_outboard_deg", "spoiler_1_deg", "spoiler_2_deg",
    "spoiler_3_deg", "spoiler_4_deg", "spoiler_5_deg", "spoiler_6_deg", "spoiler_7_deg", "spoiler_8_deg",
    "spoiler_9_deg", "spoiler_10_deg", "spoiler_11_deg", "spoiler_12_deg",
)
#: Tables looked up per side with a state-dependent variable (not pre-located).
PER_SIDE_TABLES = ("KdAI", "dCloutboardailerons#0", "dCloutboardailerons#1")
_REQUIRED_TABLES = TABLE_KEYS + PER_SIDE_TABLES

# Slot numbers (generated from TABLE_KEYS, SIDE_KEYS and VARIABLES: "S_" + key with "#" and "[" as
# "_" and "]" dropped; "V_" + variable; tests/aero/test_aero_b747_plan.py checks each against its
# key). Compiled, they are C ints (b747_build_up.pxd).
(
    S_CLalpha_0, S_CLalpha_1, S_CLalpha_2, S_CLalpha_3, S_dCLae_1, S_dCLae_3, S_dCLalphaae_1,
    S_dCLalphaae_3, S_dCLalphadot, S_dCLqdot_0, S_dCLqdot_1, S_dCLnz_1, S_dCLnz_3, S_k_stab,
    S_dCL_stabilizer, S_CLde_inboard, S_CLde_outboard, S_Cmde_inboard, S_Cmde_outboard, S_dCLge,
    S_dCLgear_0, S_dCLgear_1, S_dCLspoilers_12, S_KBge, S_KAge, S_FspoilersGE, S_kCD, S_CD0, S_CDmach,
    S_dCDbeta, S_dCD_stabilizer, S_dCDgear_0, S_dCDgear_1, S_dCDge, S_dCDrudder, S_dCDsp_0, S_dCDsp_1, S_FD,
    S_FyB, S_dCybsideslip, S_dCybaeroelastic, S_Cyp_0, S_Cyp_1, S_Cyp_2, S_Cyp_3, S_Cyr_0, S_Cyr_1, S_CyRu,
    S_CyRl, S_CyRuaeroelastic, S_CyRlaeroelastic, S_Fbeta, S_Clb_1, S_Clb_3, S_Clb_4, S_Clb_5, S_Clp_0,
    S_Clp_1, S_Clr, S_dClraeroelastic, S_ClspM, S_dClsp1, S_dClsp2, S_Clinboardeffect,
    S_dClinboardaeroelastic, S_dCl_rera_inboard_aeroelastic, S_dClRu, S_dClRl, S_dClRu_aeroelastic,
    S_dClRl_aeroelastic, S_Cmalpha, S_dCmsideslip, S_dCm_aeroelasticity_1, S_dCm_aeroelasticity_3,
    S_dCm_alphaae_1, S_dCm_alphaae_3, S_dCmrateaoa_0, S_dCmrateaoa_1, S_Cmq, S_dCmdnz_1, S_dCmdnz_3,
    S_dCm_stabilizer_0, S_dCm_stabilizer_1, S_dCmgear_0, S_dCmgear_1, S_dCmge, S_Fnbeta, S_Cnb_alpha,
    S_Cnb_aeroelastic, S_Cnb_rate_0, S_Cnb_rate_1, S_Cnp_0, S_Cnp_1, S_Cnp_2, S_Cnp_3, S_Cnp_4, S_Cnp_5,
    S_Cnr_0, S_Cnr_1, S_Cnr_2, S_CnspM, S_FCnspoilersGE, S_dCnsp1, S_dCnsp2, S_CnRu, S_CnRl,
    S_CnRuaeroelastic, S_CnRlaeroelastic, S_dCLspoilers_0, S_dCLspoilers_1, S_dCLspoilers_2,
    S_dCLspoilers_3, S_dCLspoilers_4, S_dCLspoilers_5, S_dCLspoilers_6, S_dCLspoilers_7, S_dCLspoilers_8,
    S_dCLspoilers_9, S_dCLspoilers_10, S_dCLspoilers_11, S_dCnsp_0, S_dCnsp_1, S_dCnsp_2, S_dCnsp_3,
    S_dCnsp_4, S_dCnsp_7, S_dCnsp_8, S_dCnsp_9, S_dCnsp_10, S_dCnsp_11, S_dCLsp45_0, S_dCLsp45_1,
    S_dCLsp45_2, S_dCLsp_aeroelastic_0, S_dCLsp_aeroelastic_1, S_dCLsp_aeroelastic_2, S_KdAI_left,
    S_KdAI_right, S_dCloutboardailerons_1_left, S_dCloutboardailerons_0_right,
) = range(len(TABLE_KEYS) + len(SIDE_KEYS))
(
    V_alpha_wing_deg, V_beta_deg, V_flaps_deg, V_mach, V_density_altitude_ft, V_ve_kts, V_cg_percent_mac,
    V_h_gear_ft, V_rudder_deg, V_CL_star, V_aileron_left_inboard_deg, V_aileron_right_inboard_deg,
    V_aileron_left_outboard_deg, V_aileron_right_outboard_deg, V_spoiler_1_deg, V_spoiler_2_deg,
    V_spoiler_3_deg, V_spoiler_4_deg, V_spoiler_5_deg, V_spoiler_6_deg, V_spoiler_7_deg, V_spoiler_8_deg,
    V_spoiler_9_deg, V_spoiler_10_deg, V_spoiler_11_deg, V_spoiler_12_deg,
) = range(len(VARIABLES))
