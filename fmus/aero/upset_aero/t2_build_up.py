# cython: boundscheck=False, wraparound=False
"""NASA T2 (GTM) aerodynamic model applied to the B-747: variant ``"t2"``.

The build-up is GTM_DesignSim's, as described in ``gtm/INVENTORY.md``
section 5 (undamaged airplane) and thesis eqs 3.13-3.14:

    C6_body = Basic(alpha, beta) + Controls + Dynamic          (body axes, 25 % MAC)

* Basic: ``C6_bas`` + ``dC3_sym`` (g_sym = 1, the GTM default; dC3_sym is all zeros).
* Controls (INVENTORY 5.1): rudder with the negative-only table mirrored,
  upper/lower split gains; right aileron table, left by mirroring (-beta,
  lateral signs flipped); spoilers per wing and segment with split gains;
  stabilizer ``E0 = dC3_ele(stab, 0)``; four elevator segments
  ``0.25 (dC3_ele(stab, d_i) - E0)`` with the roll/yaw coupling arms; flaps as
  per-degree constants; landing gear.
* Dynamic: the Hybrid Kalviste split (thesis eqs 3.21-3.23, the three cases of
  INVENTORY 5.2; :mod:`.dynamic`) into forced-oscillation (``dC3_p/q/r``) and rotary-balance
  (``dC6_w``) lookups, rates made nondimensional with b/(2V) and c/(2V).
* Extrapolation (INVENTORY 5.4): linear in every dimension of every table;
  only the rotary rate Omega^ is clipped to +-0.5, as in GTM_DesignSim.

Choices of this project (parameters of :class:`T2Options`, see docs/aero_t2.md):

* ``subtract_fo_zero_rate`` (default True): the forced-oscillation tables are
  not zero at zero rate (INVENTORY 8.3); their zero-rate row is subtracted so
  the dynamic term vanishes at zero rates and the static data stay in Basic.
  False reproduces GTM_DesignSim, which adds the offsets.
* Rates are made nondimensional with the *B-747* span and chord (the thesis
  applies the T2 coefficients to the B-747 as nondimensional data).
* B-747 surfaces -> T2 surfaces (thesis 3.4.2: deflections matched at equal
  angle): see :class:`T2SurfaceMap`.

Angles inside this module are in degrees (the tables' unit); the public
``evaluate`` takes the SI :class:`~upset_aero.state.AeroState`.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass

import numpy as np

from upset_common.physics import DEG_PER_RAD, FOOT

from .database import AeroDatabase
from .dynamic import OMEGA_HAT_MAX, KalvisteSplit, kalviste_parts, nondimensional_parts, nondimensional_rates
from .state import OutOfDatabase, StateValues, values_of
from .tables import Axis, OutOfRange, PreLookup, Table, resample_linear, union_breakpoints

#: Range of the T2 flap data [deg]: the per-degree constants hold for the 0-30 deg actuator range
#: (INVENTORY 6); beyond it they are extrapolated and flagged.
FLAP_RANGE = (0.0, 30.0)
_FLAP_LO, _FLAP_HI = FLAP_RANGE     # typed copies (C doubles when compiled)
#: Lateral-sign mirror for left-wing surfaces, [CX CY CZ Cl Cm Cn] (INVENTORY 5.1).
MIRROR = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
#: Rudder split gains upper/lower, [CX CY CZ Cl Cm Cn] (INVENTORY 5.1, from gtm_design.mdl).
RUDDER_UPPER = np.array([0.5, 0.5, 0.5, 0.67, 0.67, 0.5])
RUDDER_LOWER = np.array([0.5, 0.5, 0.5, 0.33, 0.33, 0.5])
#: Spoiler split gains inboard/outboard (INVENTORY 5.1).
SPOILER_INBOARD = np.array([0.45, 0.45, 0.45, 0.26, 0.45, 0.26])
SPOILER_OUTBOARD = np.array([0.55, 0.55, 0.55, 0.74, 0.55, 0.74])
#: Elevator segment roll/yaw coupling arms a_i: Cl += a_i CZ_i, Cn += -a_i CX_i (INVENTORY 5.1),
#: segments LOB, LIB, RIB, ROB.
ELEVATOR_ARMS = (-0.07, -0.03, 0.03, 0.07)
#: Each elevator segment carries a quarter of the all-segments table (INVENTORY 5.1).
ELEVATOR_SEGMENT_SHARE = 0.25

#: Body-axis coefficient order of every vector in this module.
BODY = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")
_LONG_SLOTS = (0, 2, 4)
_LAT_SLOTS = (1, 3, 5)


def embed(data: np.ndarray, slots: tuple[int, ...]) -> np.ndarray:
    """Place a 3-output table ([CX CZ Cm] or [CY Cl Cn]) into the 6-vector slots."""
    out = np.zeros(data.shape[:data.ndim - 1] + (6,))
    out[..., list(slots)] = data
    return out


@dataclass(frozen=True)
class T2Options:
    """Project choices for the T2 model (documented in docs/aero_t2.md)."""

    #: Subtract the forced-oscillation value at zero rate (INVENTORY 8.3). False = GTM_DesignSim.
    subtract_fo_zero_rate: bool = True
    #: Reference span and chord [m] used to make rates nondimensional (B-747: b747_facts geometry).
    span: float = 195.68 * FOOT
    chord: float = 27.31 * FOOT


@dataclass(frozen=True)
class T2SurfaceMap:
    """How the B-747 surfaces (ICD inputs) drive the T2 surfaces (thesis 3.4.2).

    Deflections are matched at equal angle. T2 has one aileron per wing, used
    as the total aileron effect: its deflection is
    ``aileron_inboard_weight * inboard + aileron_outboard_weight * outboard``
    of that wing (default: the inboard aileron, the one active in every flap
    setting, whose +-20 deg range matches T2's actuator range). All four T2
    elevator segments follow the B-747 elevator, both T2 rudders the rudder,
    the four T2 flap segments the flaps. T2 spoilers per wing: inboard = mean
    of the two inboard B-747 panels (5, 6 left; 7, 8 right), outboard = mean of
    the four outboard panels (1-4 left; 9-12 right); panels numbered 1..12
    from the left tip (docs/icd.md).
    """

    aileron_inboard_weight: float = 1.0
    aileron_outboard_weight: float = 0.0
    left_inboard_panels: tuple[int, ...] = (5, 6)
    left_outboard_panels: tuple[int, ...] = (1, 2, 3, 4)
    right_inboard_panels: tuple[int, ...] = (7, 8)
    right_outboard_panels: tuple[int, ...] = (9, 10, 11, 12)


@dataclass(slots=True)
class T2Surfaces:
    """T2 surface deflections [deg] (INVENTORY 3 signs; all equal to the B-747 signs) and gear [0..1]."""

    elevator: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # LOB, LIB, RIB, ROB
    stabilizer: float = 0.0
    aileron_left: float = 0.0
    aileron_right: float = 0.0
    spoiler_left_inboard: float = 0.0
    spoiler_left_outboard: float = 0.0
    spoiler_right_inboard: float = 0.0
    spoiler_right_outboard: float = 0.0
    rudder_upper: float = 0.0
    rudder_lower: float = 0.0
    flaps: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # LOB, LIB, RIB, ROB
    gear: float = 0.0


#: Slots of a T2 surface buffer (:func:`map_into`): the four elevator segments LOB, LIB, RIB, ROB,
#: stabilizer, ailerons left and right, spoilers left inboard, left outboard, right inboard, right
#: outboard, rudders upper and lower, the four flap segments LOB, LIB, RIB, ROB [deg], gear [0..1]
#: (C integers when compiled, t2_build_up.pxd).
(_ELEVATOR, _STABILIZER, _AILERON_LEFT, _AILERON_RIGHT, _SPOILER_LI, _SPOILER_LO, _SPOILER_RI, _SPOILER_RO,
 _RUDDER_UPPER, _RUDDER_LOWER, _FLAPS_AT, _GEAR) = (0, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 17)
N_SURFACE_SLOTS = 18
_DEG = DEG_PER_RAD    # typed copy (a C double when compiled)


def map_b747_surfaces(state, mapping: T2SurfaceMap, out: T2Surfaces | None = None) -> T2Surfaces:
    """B-747 surface positions (SI, from an AeroState) -> T2 deflections [deg] (thesis 3.4.2)."""
    buf = array("d", bytes(8 * N_SURFACE_SLOTS))
    map_into(buf, values_of(state, StateValues()), mapping.aileron_inboard_weight,
             mapping.aileron_outboard_weight, mapping.left_inboard_panels, mapping.left_outboard_panels,
             mapping.right_inboard_panels, mapping.right_outboard_panels)
    out = out if out is not None else T2Surfaces()
    out.elevator = (buf[_ELEVATOR], buf[_ELEVATOR + 1], buf[_ELEVATOR + 2], buf[_ELEVATOR + 3])
    out.stabilizer = buf[_STABILIZER]
    out.aileron_left = buf[_AILERON_LEFT]
    out.aileron_right = buf[_AILERON_RIGHT]
    out.spoiler_left_inboard = buf[_SPOILER_LI]
    out.spoiler_left_outboard = buf[_SPOILER_LO]
    out.spoiler_right_inboard = buf[_SPOILER_RI]
    out.spoiler_right_outboard = buf[_SPOILER_RO]
    out.rudder_upper = buf[_RUDDER_UPPER]
    out.rudder_lower = buf[_RUDDER_LOWER]
    out.flaps = (buf[_FLAPS_AT], buf[_FLAPS_AT + 1], buf[_FLAPS_AT + 2], buf[_FLAPS_AT + 3])
    out.gear = buf[_GEAR]
    return out


def map_into(buf, state, wi: float, wo: float, left_inboard: tuple, left_outboard: tuple,
             right_inboard: tuple, right_outboard: tuple) -> None:
    """:func:`map_b747_surfaces` into the float64 buffer ``buf`` (slots above): ``wi``, ``wo`` the
    aileron weights and the four panel tuples of a :class:`T2SurfaceMap`."""
    elevator = float(state.elevator) * _DEG     # float(): a C double when compiled, the same value
    for j in range(4):
        buf[_ELEVATOR + j] = elevator
    buf[_STABILIZER] = float(state.stabilizer) * _DEG
    buf[_AILERON_LEFT] = (wi * float(state.aileron_left_inboard)
                          + wo * float(state.aileron_left_outboard)) * _DEG
    buf[_AILERON_RIGHT] = (wi * float(state.aileron_right_inboard)
                           + wo * float(state.aileron_right_outboard)) * _DEG
    spo = state.spoilers
    buf[_SPOILER_LI] = _mean_panels(spo, left_inboard)
    buf[_SPOILER_LO] = _mean_panels(spo, left_outboard)
    buf[_SPOILER_RI] = _mean_panels(spo, right_inboard)
    buf[_SPOILER_RO] = _mean_panels(spo, right_outboard)
    rudder = float(state.rudder) * _DEG
    buf[_RUDDER_UPPER] = rudder
    buf[_RUDDER_LOWER] = rudder
    flaps = float(state.flaps) * _DEG
    for j in range(4):
        buf[_FLAPS_AT + j] = flaps
    buf[_GEAR] = state.gear


def surfaces_into(buf, s: T2Surfaces) -> None:
    """The deflections of ``s`` into the float64 buffer ``buf`` (slots of :func:`map_into`)."""
    for j in range(4):
        buf[_ELEVATOR + j] = s.elevator[j]
        buf[_FLAPS_AT + j] = s.flaps[j]
    buf[_STABILIZER] = s.stabilizer
    buf[_AILERON_LEFT] = s.aileron_left
    buf[_AILERON_RIGHT] = s.aileron_right
    buf[_SPOILER_LI] = s.spoiler_left_inboard
    buf[_SPOILER_LO] = s.spoiler_left_outboard
    buf[_SPOILER_RI] = s.spoiler_right_inboard
    buf[_SPOILER_RO] = s.spoiler_right_outboard
    buf[_RUDDER_UPPER] = s.rudder_upper
    buf[_RUDDER_LOWER] = s.rudder_lower
    buf[_GEAR] = s.gear


def _mean_panels(spoilers, panels: tuple) -> float:
    """Mean deflection [deg] of the given panels (numbered from 1)."""
    total = 0.0
    for i in panels:
        total += float(spoilers[i - 1])
    return total * _DEG / len(panels)


#: OutOfDatabase bits as plain ints (the fast path's flags: no IntFlag operations per call).
_ALPHA_LOW, _ALPHA_HIGH, _BETA, _CONTROL, _FLAPS, _RATE = (
    int(OutOfDatabase.ALPHA_LOW), int(OutOfDatabase.ALPHA_HIGH), int(OutOfDatabase.BETA),
    int(OutOfDatabase.CONTROL), int(OutOfDatabase.FLAPS), int(OutOfDatabase.RATE))

#: Row order of the term array returned by the T2 models (body axes, [CX CY CZ Cl Cm Cn] each).
TERM_ROWS = ("basic", "dynamic", "elevator", "stabilizer", "aileron", "spoiler", "rudder", "flaps",
             "gear", "other")
N_TERMS = len(TERM_ROWS)
#: Room for the (key, weight) pairs of one build-up: basic 1, stabilizer 2, four elevator segments 6
#: each, ailerons 4, spoilers 8, rudders 4, gear 2, forced oscillation 6, rotary 4.
_MAX_PAIRS = 64


class _Slab:
    """Layout of one slab: named blocks of 6-vectors, each with its row offset and shape."""

    def __init__(self) -> None:
        self.blocks: dict[str, np.ndarray] = {}
        self.base: dict[str, int] = {}
        self.shape: dict[str, tuple[int, ...]] = {}
        self.rows = 0

    def add(self, name: str, data: np.ndarray, lead: int) -> None:
        """``data`` has ``lead`` grid axes (interpolated by the slab table) then block axes, then 6."""
        block_shape = data.shape[lead:data.ndim - 1]
        self.blocks[name] = data.reshape(data.shape[:lead] + (-1,))
        self.base[name] = self.rows
        self.shape[name] = block_shape
        self.rows += int(np.prod(block_shape, dtype=np.int64))

    def data(self) -> np.ndarray:
        return np.concatenate(list(self.blocks.values()), axis=-1)


def _coupled(ele6: np.ndarray, arm: float, share: float) -> np.ndarray:
    """share * elevator increment with the roll/yaw coupling Cl += a CZ, Cn -= a CX (INVENTORY 5.1)."""
    out = share * ele6.copy()
    out[..., 3] += arm * share * ele6[..., 2]
    out[..., 5] -= arm * share * ele6[..., 0]
    return out


class T2Model:
    """The T2 build-up of INVENTORY 5.1-5.2, evaluated fast with slabs (thesis end of 3.4.3).

    Multilinear interpolation is separable. Every (alpha, beta) table is first
    interpolated in (alpha, beta) all at once - the tables, already multiplied
    by their split gains, mirror signs and coupling arms, are stacked as the
    outputs of one 2-D table on the common A32 x B27 grid - once at +beta and
    once at -beta (left wing, mirrored rudder). The forced-oscillation and
    rotary tables are resampled exactly onto the union of their alpha
    breakpoints (linear extrapolation preserved) and stacked into one 1-D alpha
    table. The remaining deflection/rate interpolation is a weighted sum of
    slab rows, done for all terms in one matrix product. Results equal the
    literal build-up, one table lookup per term (``tests/aero/t2_reference.py``),
    to rounding (tested to 1e-12). ``evaluate`` returns the body-axis term rows
    (:data:`TERM_ROWS`) and the out-of-database bits.
    """

    def __init__(self, db: AeroDatabase, options: T2Options | None = None,
                 mapping: T2SurfaceMap | None = None) -> None:
        self.options = options or T2Options()
        self.mapping = mapping or T2SurfaceMap()
        ext = OutOfRange.EXTRAPOLATE
        bas = db.record("C6_bas")
        sym = db.record("dC3_sym")
        basic = bas.data + embed(sym.data, _LAT_SLOTS)  # g_sym = 1 (INVENTORY 5.1)
        self.t_basic: Table = db.table("C6_bas", ext, data=basic)
        ele = db.record("dC3_ele")
        self.t_ele = db.table("dC3_ele", ext, data=embed(ele.data, _LONG_SLOTS), outputs=BODY)
        self.t_ail = db.table("dC6_ail", ext)
        self.t_rud = db.table("dC6_rud", ext)
        self.t_spo = db.table("dC6_spo", ext)
        lgr = db.record("dC3_lgr")
        self.t_gear = db.table("dC3_lgr", ext, data=embed(lgr.data, _LONG_SLOTS), outputs=BODY)
        self.t_p = self._fo_table(db, "dC3_p", _LAT_SLOTS)
        self.t_q = self._fo_table(db, "dC3_q", _LONG_SLOTS)
        self.t_r = self._fo_table(db, "dC3_r", _LAT_SLOTS)
        self.t_w = db.table("dC6_w", ext)
        # flap derivatives per degree, segments LOB, LIB, RIB, ROB
        self.flap_derivatives = np.stack([db.constant(k) for k in
                                          ("flaplob", "flaplib", "flaprib", "flaprob")])
        # pre-lookups, one per breakpoint vector (shared by the tables on it)
        alpha_axis, beta_axis = self.t_basic.axes
        self.pl_alpha = PreLookup(alpha_axis)
        self.pl_beta = PreLookup(beta_axis)
        self.pl_beta_mirror = PreLookup(beta_axis)
        self.pl_stab = PreLookup(self.t_ele.axes[2])
        self.pl_elev = PreLookup(self.t_ele.axes[3])
        self.pl_elev_zero = PreLookup(self.t_ele.axes[3])
        self.pl_elev_zero.locate(0.0)
        self.pl_ail = PreLookup(self.t_ail.axes[2])
        self.pl_rud = PreLookup(self.t_rud.axes[2])
        self.pl_spo = PreLookup(self.t_spo.axes[2])
        self.pl_gear = PreLookup(self.t_gear.axes[1])
        self.pl_phat = PreLookup(self.t_p.axes[1])
        self.pl_qhat = PreLookup(self.t_q.axes[1])
        self.pl_rhat = PreLookup(self.t_r.axes[1])
        self.pl_what = PreLookup(self.t_w.axes[1])
        self.pl_beta_w = PreLookup(self.t_w.axes[2])
        self._surfaces = T2Surfaces()
        m = self.mapping
        self._wi, self._wo = float(m.aileron_inboard_weight), float(m.aileron_outboard_weight)
        self._panels = (tuple(m.left_inboard_panels), tuple(m.left_outboard_panels),
                        tuple(m.right_inboard_panels), tuple(m.right_outboard_panels))
        #: the T2 surface deflections of the last build-up (slots of :func:`map_into`)
        self._surface_buf = array("d", bytes(8 * N_SURFACE_SLOTS))
        self._state_values = StateValues()   # the state's fields, read once per evaluation
        self._span, self._chord = float(self.options.span), float(self.options.chord)
        #: term rows of the last evaluation (:data:`TERM_ROWS` x [CX CY CZ Cl Cm Cn], row-major)
        self.flat = array("d", bytes(8 * N_TERMS * 6))
        self._flat = self.flat        # the same buffer (a typed view when compiled: t2_build_up.pxd)
        self._flap_derivatives = array("d", self.flap_derivatives.reshape(-1).tolist())
        self.flags = 0
        #: the Hybrid Kalviste split of the last build-up (case 0: none yet; :attr:`last_split`) and
        #: its nondimensional oscillatory roll and pitch rates p^, q^
        self._omega = self._p_osc = self._q_osc = self._r_osc = 0.0
        self._case = 0
        self.p_hat_osc = self.q_hat_osc = 0.0
        self._build_slabs()

    def _build_slabs(self) -> None:
        """Stack the tables into the static, mirrored and dynamic slabs (class doc)."""
        ext = OutOfRange.EXTRAPOLATE
        alpha_axis, beta_axis = self.t_basic.axes
        n_a, n_b = len(alpha_axis), len(beta_axis)
        ele = self.t_ele.data  # (a, b, stab, elev, 6)
        self._elev_zero = self.pl_elev_zero.index  # elev breakpoint 0 deg: exact, fraction 0
        ail, rud, spo = self.t_ail.data, self.t_rud.data, self.t_spo.data
        gear = np.broadcast_to(self.t_gear.data[:, None], (n_a, n_b) + self.t_gear.data.shape[1:])
        main = _Slab()
        main.add("basic", self.t_basic.data[:, :, None, :], 2)
        main.add("ele0", ele[:, :, :, self._elev_zero, :], 2)
        for k, arm in enumerate(ELEVATOR_ARMS):
            main.add(f"ele_seg{k}", _coupled(ele, arm, ELEVATOR_SEGMENT_SHARE), 2)
        main.add("ele_all", sum(_coupled(ele, arm, ELEVATOR_SEGMENT_SHARE) for arm in ELEVATOR_ARMS), 2)
        main.add("ail", ail, 2)
        main.add("spo_in", SPOILER_INBOARD * spo, 2)
        main.add("spo_out", SPOILER_OUTBOARD * spo, 2)
        main.add("rud_u", RUDDER_UPPER * rud, 2)
        main.add("rud_l", RUDDER_LOWER * rud, 2)
        main.add("rud_ul", (RUDDER_UPPER + RUDDER_LOWER) * rud, 2)
        main.add("gear", np.ascontiguousarray(gear), 2)
        mirror = _Slab()
        mirror.add("ail", MIRROR * ail, 2)
        mirror.add("spo_in", MIRROR * SPOILER_INBOARD * spo, 2)
        mirror.add("spo_out", MIRROR * SPOILER_OUTBOARD * spo, 2)
        mirror.add("rud_u", MIRROR * RUDDER_UPPER * rud, 2)
        mirror.add("rud_l", MIRROR * RUDDER_LOWER * rud, 2)
        mirror.add("rud_ul", MIRROR * (RUDDER_UPPER + RUDDER_LOWER) * rud, 2)
        dyn_tables = {"p": self.t_p, "q": self.t_q, "r": self.t_r, "w": self.t_w}
        union = Axis("alpha_dynamic", union_breakpoints(*(t.axes[0] for t in dyn_tables.values())))
        dyn = _Slab()
        for key, t in dyn_tables.items():
            dyn.add(key, resample_linear(t.axes[0], t.data, union.breakpoints), 1)
        self.t_main = Table("t2_static_slab", [alpha_axis, beta_axis], main.data(), ext,
                            [f"s{i}" for i in range(6 * main.rows)])
        self.t_mirror = Table("t2_static_slab_mirror", [alpha_axis, beta_axis], mirror.data(), ext,
                              [f"m{i}" for i in range(6 * mirror.rows)])
        self.t_dyn = Table("t2_dynamic_slab", [union], dyn.data(), ext,
                           [f"d{i}" for i in range(6 * dyn.rows)])
        self.pl_alpha_dyn = PreLookup(union)
        # one buffer holding the three slab outputs, viewed as rows of 6
        self._n_main, self._n_mirror, self._n_dyn = main.rows, mirror.rows, dyn.rows
        self._n_rows = main.rows + mirror.rows + dyn.rows
        off_mirror = main.rows
        off_dyn = main.rows + mirror.rows
        self._b = {f"m.{k}": v for k, v in main.base.items()}
        self._b.update({f"x.{k}": off_mirror + v for k, v in mirror.base.items()})
        self._b.update({f"d.{k}": off_dyn + v for k, v in dyn.base.items()})
        # the keys of the blocks' first rows: term row * (slab rows) + the block's slab row
        B, n = self._b, self._n_rows
        self._k_basic = B["m.basic"]
        self._k_ele0 = 3 * n + B["m.ele0"]
        self._k_ele_all = 2 * n + B["m.ele_all"]
        self._k_ele_seg = tuple(2 * n + B[f"m.ele_seg{j}"] for j in range(4))
        self._k_ail, self._kx_ail = 4 * n + B["m.ail"], 4 * n + B["x.ail"]
        self._k_spo_in, self._k_spo_out = 5 * n + B["m.spo_in"], 5 * n + B["m.spo_out"]
        self._kx_spo_in, self._kx_spo_out = 5 * n + B["x.spo_in"], 5 * n + B["x.spo_out"]
        self._k_rud_ul, self._kx_rud_ul = 6 * n + B["m.rud_ul"], 6 * n + B["x.rud_ul"]
        self._k_rud_u, self._kx_rud_u = 6 * n + B["m.rud_u"], 6 * n + B["x.rud_u"]
        self._k_rud_l, self._kx_rud_l = 6 * n + B["m.rud_l"], 6 * n + B["x.rud_l"]
        self._k_gear = 8 * n + B["m.gear"]
        self._k_dyn_p, self._k_dyn_q = n + B["d.p"], n + B["d.q"]
        self._k_dyn_r, self._k_dyn_w = n + B["d.r"], n + B["d.w"]
        # the slab data flat (grid point, output; row-major) for the term sums of _sum_terms
        self._main_data = _flat_array(self.t_main.data)
        self._mirror_data = _flat_array(self.t_mirror.data)
        self._dyn_data = _flat_array(self.t_dyn.data)
        self._stride_main_alpha = n_b * 6 * main.rows
        self._stride_mirror_alpha = n_b * 6 * mirror.rows
        #: the (key, weight) pairs the last build-up collected (key = term * slab rows + slab row):
        #: the first ``_n_keys`` entries of these buffers
        self._key_buf = array("i", bytes(4 * _MAX_PAIRS))
        self._wt_buf = array("d", bytes(8 * _MAX_PAIRS))
        self._n_keys = 0
        self._stride_elev = len(self.t_ele.axes[3])
        self._stride_beta_w = len(self.t_w.axes[2])
        # ranges for the out-of-database bits
        self._dyn_alpha_range = (max(t.axes[0].lower for t in dyn_tables.values()),
                                 min(t.axes[0].upper for t in dyn_tables.values()))
        self._basic_lookup = self.t_basic.kept_lookup([self.pl_alpha, self.pl_beta])

    def _fo_table(self, db: AeroDatabase, name: str, slots: tuple[int, ...]) -> Table:
        """Forced-oscillation table embedded into 6 outputs, zero-rate row subtracted if chosen."""
        rec = db.record(name)
        data = rec.data
        if self.options.subtract_fo_zero_rate:
            zero = np.flatnonzero(rec.breakpoints[1] == 0.0)
            if zero.size != 1:
                raise ValueError(f"table '{name}': no single zero-rate breakpoint")
            data = data - data[:, zero[0]:zero[0] + 1, :]
        return db.table(name, OutOfRange.EXTRAPOLATE, data=embed(data, slots), outputs=BODY)

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, state) -> tuple[np.ndarray, int]:
        """Body-axis term rows (10 x [CX CY CZ Cl Cm Cn]) and OutOfDatabase bits for an AeroState."""
        surfaces = map_b747_surfaces(state, self.mapping, self._surfaces)
        return self.evaluate_t2(state.alpha, state.beta, state.V_tas, state.p, state.q, state.r, surfaces)

    def evaluate_flat(self, state) -> int:
        """:meth:`evaluate` into :attr:`flat` (the hot path: no array made); the OutOfDatabase bits."""
        st = values_of(state, self._state_values)
        buf = self._surface_buf
        li, lo, ri, ro = self._panels
        map_into(buf, st, self._wi, self._wo, li, lo, ri, ro)
        return self._build_up(st.alpha, st.beta, st.V_tas, st.p, st.q, st.r, buf)

    @property
    def last_split(self) -> KalvisteSplit | None:
        """The Hybrid Kalviste split of the last build-up (None before the first)."""
        if self._case == 0:
            return None
        return KalvisteSplit(self._omega, self._p_osc, self._q_osc, self._r_osc, self._case)

    @last_split.setter
    def last_split(self, split: KalvisteSplit) -> None:
        self._omega, self._p_osc, self._q_osc, self._r_osc, self._case = split

    def evaluate_t2(self, alpha: float, beta: float, V: float, p: float, q: float, r: float,
                    s: T2Surfaces) -> tuple[np.ndarray, int]:
        """Build-up for T2 surface deflections [deg]; alpha, beta [rad], V [m/s], p q r [rad/s]:
        the term rows (a new (10, 6) array) and the OutOfDatabase bits."""
        flags = self.build_up(alpha, beta, V, p, q, r, s)
        return np.array(self.flat).reshape(N_TERMS, 6), flags

    def build_up(self, alpha: float, beta: float, V: float, p: float, q: float, r: float,
                 s: T2Surfaces) -> int:
        """:meth:`evaluate_t2` into :attr:`flat`; the OutOfDatabase bits."""
        buf = self._surface_buf
        surfaces_into(buf, s)
        return self._build_up(alpha, beta, V, p, q, r, buf)

    def _build_up(self, alpha: float, beta: float, V: float, p: float, q: float, r: float, s) -> int:
        """:meth:`build_up` of the surface buffer ``s`` (slots of :func:`map_into`).

        Collects (term, slab row, weight) triples for every interpolation, then sums each term row
        over its slab rows, each interpolated at this alpha/beta (:func:`_sum_terms`).
        """
        a_deg = alpha * DEG_PER_RAD
        b_deg = beta * DEG_PER_RAD
        flags = self._locate_alpha_beta(a_deg, b_deg)
        self.pl_beta_mirror.locate(-b_deg)
        # keys = term * n + slab row (the offsets _k_* hold term * n + block start); weights alongside
        keys, wts = self._key_buf, self._wt_buf
        keys[0] = self._k_basic
        wts[0] = 1.0
        self._n_keys = 1
        # stabilizer E0 = ele(stab, 0); elevator segments 0.25 M_i (ele(stab, d_i) - E0)
        pl_stab = self.pl_stab
        out_of_range = self._add_pair(pl_stab, s[_STABILIZER], self._k_ele0)
        si, sf = pl_stab.index, pl_stab.fraction
        e = _ELEVATOR
        if s[e] == s[e + 1] and s[e + 1] == s[e + 2] and s[e + 2] == s[e + 3]:
            out_of_range |= self._add_elevator(self._k_ele_all, s[e], si, sf)
        else:
            for j in range(4):
                out_of_range |= self._add_elevator(self._k_ele_seg[j], s[e + j], si, sf)
        # ailerons: right from the +beta slab, left from the mirrored -beta slab
        pl_ail = self.pl_ail
        out_of_range |= self._add_pair(pl_ail, s[_AILERON_RIGHT], self._k_ail)
        out_of_range |= self._add_pair(pl_ail, s[_AILERON_LEFT], self._kx_ail)
        # spoilers (split gains are in the slab): right inboard, right outboard, left inboard, left outboard
        pl_spo = self.pl_spo
        if s[_SPOILER_RI] != 0.0:
            out_of_range |= self._add_pair(pl_spo, s[_SPOILER_RI], self._k_spo_in)
        if s[_SPOILER_RO] != 0.0:
            out_of_range |= self._add_pair(pl_spo, s[_SPOILER_RO], self._k_spo_out)
        if s[_SPOILER_LI] != 0.0:
            out_of_range |= self._add_pair(pl_spo, s[_SPOILER_LI], self._kx_spo_in)
        if s[_SPOILER_LO] != 0.0:
            out_of_range |= self._add_pair(pl_spo, s[_SPOILER_LO], self._kx_spo_out)
        # rudder: negative-only table; delta >= 0 uses the mirrored slab at -delta
        if s[_RUDDER_UPPER] == s[_RUDDER_LOWER]:
            out_of_range |= self._add_rudder(s[_RUDDER_UPPER], self._k_rud_ul, self._kx_rud_ul)
        else:
            out_of_range |= self._add_rudder(s[_RUDDER_UPPER], self._k_rud_u, self._kx_rud_u)
            out_of_range |= self._add_rudder(s[_RUDDER_LOWER], self._k_rud_l, self._kx_rud_l)
        out_of_range |= self._add_pair(self.pl_gear, s[_GEAR], self._k_gear)
        if out_of_range:
            flags |= _CONTROL
        for j in range(4):
            d = s[_FLAPS_AT + j]
            if d < _FLAP_LO or d > _FLAP_HI:
                flags |= _FLAPS
                break
        # dynamic (Hybrid Kalviste): forced oscillation + rotary from the dynamic slab
        omega, p_osc, q_osc, r_osc, case = kalviste_parts(p, q, r, alpha, beta)
        self._omega, self._p_osc, self._q_osc, self._r_osc, self._case = omega, p_osc, q_osc, r_osc, case
        w_hat, p_hat, q_hat, r_hat = nondimensional_parts(omega, p_osc, q_osc, r_osc, V, self._span,
                                                          self._chord)
        self.p_hat_osc, self.q_hat_osc = p_hat, q_hat
        dyn_out = False
        if w_hat > OMEGA_HAT_MAX:
            w_hat, dyn_out = OMEGA_HAT_MAX, True
        elif w_hat < -OMEGA_HAT_MAX:
            w_hat, dyn_out = -OMEGA_HAT_MAX, True
        self.pl_alpha_dyn.locate(a_deg)
        dyn_out |= self._add_pair(self.pl_phat, p_hat, self._k_dyn_p)
        dyn_out |= self._add_pair(self.pl_qhat, q_hat, self._k_dyn_q)
        dyn_out |= self._add_pair(self.pl_rhat, r_hat, self._k_dyn_r)
        pw, pbw = self.pl_what, self.pl_beta_w
        pw.locate(w_hat)
        pbw.locate(b_deg)
        nbw = self._stride_beta_w
        wf, bf = pw.fraction, pbw.fraction
        k = self._k_dyn_w + pw.index * nbw + pbw.index
        n = self._n_keys
        keys[n], keys[n + 1], keys[n + 2], keys[n + 3] = k, k + 1, k + nbw, k + nbw + 1
        wts[n], wts[n + 1], wts[n + 2], wts[n + 3] = ((1.0 - wf) * (1.0 - bf), (1.0 - wf) * bf,
                                                      wf * (1.0 - bf), wf * bf)
        self._n_keys = n + 4
        lo, hi = self._dyn_alpha_range
        if dyn_out or pbw.below or pbw.above or a_deg < lo or a_deg > hi:
            flags |= _RATE
        self._sum(True, self._flat)
        flat = self._flat
        fd = self._flap_derivatives
        f0, f1, f2, f3 = s[_FLAPS_AT], s[_FLAPS_AT + 1], s[_FLAPS_AT + 2], s[_FLAPS_AT + 3]
        for j in range(6):
            flat[42 + j] = f0 * fd[j] + f1 * fd[6 + j] + f2 * fd[12 + j] + f3 * fd[18 + j]
        self.flags = flags
        return flags

    def _add_pair(self, pl: PreLookup, d: float, k) -> bool:
        """Locate ``d`` on ``pl`` and add its two (key, weight) pairs from key ``k`` (term * n + the
        block's slab row); whether ``d`` is beyond the breakpoints."""
        pl.locate(d)
        i = k + pl.index
        f = pl.fraction
        n = self._n_keys
        keys, wts = self._key_buf, self._wt_buf
        keys[n], keys[n + 1] = i, i + 1
        wts[n], wts[n + 1] = 1.0 - f, f
        self._n_keys = n + 2
        return pl.below or pl.above

    def _add_rudder(self, d: float, k, kx) -> bool:
        """The two (key, weight) pairs of one rudder at deflection ``d`` [deg] (the negative-only table:
        ``d >= 0`` from the mirrored slab's key ``kx`` at -d, else from key ``k``); whether ``d`` is
        beyond the breakpoints."""
        if d >= 0.0:
            return self._add_pair(self.pl_rud, -d, kx)
        return self._add_pair(self.pl_rud, d, k)

    def _add_elevator(self, k, d: float, si, sf: float) -> bool:
        """The six (key, weight) pairs of one elevator block (key ``k``: term * n + its slab row) at
        deflection ``d`` in the located stabilizer cell ``si``, ``sf``: 0.25 M_i (ele(stab, d) -
        E0), the share and arms in the slab; whether ``d`` is beyond the breakpoints."""
        pl_elev = self.pl_elev
        pl_elev.locate(d)
        ne = self._stride_elev
        ei, ef = pl_elev.index, pl_elev.fraction
        row0 = k + si * ne
        row1 = row0 + ne
        e_zero = self._elev_zero
        g0, g1 = 1.0 - sf, sf
        n = self._n_keys
        keys, wts = self._key_buf, self._wt_buf
        keys[n], keys[n + 1], keys[n + 2] = row0 + ei, row0 + ei + 1, row0 + e_zero
        keys[n + 3], keys[n + 4], keys[n + 5] = row1 + ei, row1 + ei + 1, row1 + e_zero
        wts[n], wts[n + 1], wts[n + 2] = g0 * (1.0 - ef), g0 * ef, -g0
        wts[n + 3], wts[n + 4], wts[n + 5] = g1 * (1.0 - ef), g1 * ef, -g1
        self._n_keys = n + 6
        return pl_elev.below or pl_elev.above

    def nondimensional_rates(self, split: KalvisteSplit, V: float) -> tuple[float, float, float, float]:
        """(Omega^, p^, q^, r^) of a split at TAS ``V`` [m/s] with this model's span and chord."""
        return nondimensional_rates(split, V, self.options.span, self.options.chord)

    def basic_row(self, alpha: float, beta: float) -> tuple[list[float], int]:
        """The body-axis basic row (row 0 of :meth:`evaluate_t2`) at ``alpha``, ``beta`` [rad] and
        its alpha/sideslip out-of-database bits, without the control and dynamic terms.

        For callers that give every other T2 term zero weight (the enhanced model's B-747
        regime); the same bilinear lookup of the same table, so the same values to rounding.
        """
        flags = self._locate_alpha_beta(alpha * DEG_PER_RAD, beta * DEG_PER_RAD)
        return self._basic_lookup(), flags

    def _locate_alpha_beta(self, alpha_deg: float, beta_deg: float) -> int:
        """Locate alpha and beta [deg] on the static (alpha, beta) grid; their out-of-database bits."""
        pa, pb = self.pl_alpha, self.pl_beta
        pa.locate(alpha_deg)
        pb.locate(beta_deg)
        flags = 0
        if pa.below:
            flags |= _ALPHA_LOW
        elif pa.above:
            flags |= _ALPHA_HIGH
        if pb.below or pb.above:
            flags |= _BETA
        return flags

    def zero_sideslip_rows(self) -> np.ndarray:
        """Term rows of the state of the last :meth:`evaluate_t2` call at zero sideslip, all but the
        dynamic row (row 1, NaN here): the static and control rows of ``evaluate_t2(alpha, 0, ...)``.

        Shares that call's work: its slab-row weights (they do not depend on beta, except the
        rotary term's, which only the dynamic row reads) and its dynamic slab (the same alpha);
        only the two (alpha, beta) slabs are interpolated again, at beta 0. Bit-identical to the
        full evaluation (tests/aero/test_aero_fast_path.py). :meth:`zero_sideslip_flat` writes
        them into a buffer.
        """
        out = array("d", bytes(8 * N_TERMS * 6))
        self.zero_sideslip_flat(out)
        rows = np.array(out).reshape(N_TERMS, 6)
        rows[1] = np.nan
        return rows

    def zero_sideslip_flat(self, out) -> None:
        """:meth:`zero_sideslip_rows` into ``out`` (a float64 buffer of 60, row-major; the dynamic row
        0 there)."""
        self.pl_beta.locate(0.0)
        self.pl_beta_mirror.locate(-0.0)
        flat = self._flat
        self._sum(False, out)
        for j in range(42, 48):
            out[j] = flat[j]

    def _sum(self, dynamic: bool, out) -> None:
        """The term rows of the collected triples into ``out`` (a float64 buffer of 60): the slabs
        interpolated at the located alpha and beta (mirrored: -beta) and the dynamic slab's alpha;
        without the dynamic row (left 0) unless ``dynamic``."""
        pa, pb, pbm, pu = self.pl_alpha, self.pl_beta, self.pl_beta_mirror, self.pl_alpha_dyn
        ma = self._stride_main_alpha
        xa = self._stride_mirror_alpha
        n_main = self._n_main
        n_mirror = self._n_mirror
        main_cell = pa.index * ma + pb.index * 6 * n_main
        mirror_cell = pa.index * xa + pbm.index * 6 * n_mirror
        n_dyn = self._n_dyn
        if COMPILED:
            _sum_terms(out, self._key_buf, self._wt_buf, self._n_keys, self._n_rows, n_main,
                       n_main + n_mirror, dynamic,
                       self._main_data, main_cell, ma, 6 * n_main, pa.fraction, pb.fraction,
                       self._mirror_data, mirror_cell, xa, 6 * n_mirror, pbm.fraction,
                       self._dyn_data, pu.index * 6 * n_dyn, 6 * n_dyn, pu.fraction)
        else:
            _sum_terms_numpy(out, self._key_buf, self._wt_buf, self._n_keys, self._n_rows, n_main,
                             n_main + n_mirror, dynamic,
                             self._main_data, main_cell, ma, 6 * n_main, pa.fraction, pb.fraction,
                             self._mirror_data, mirror_cell, xa, 6 * n_mirror, pbm.fraction,
                             self._dyn_data, pu.index * 6 * n_dyn, 6 * n_dyn, pu.fraction)


def _flat_array(data: np.ndarray) -> array:
    """A table's data as one flat float64 array (grid point, output; row-major)."""
    return array("d", np.ascontiguousarray(data, dtype=np.float64).reshape(-1).tolist())


#: Compiled (``upset build``): ``_sum_terms`` is a typed C loop (t2_build_up.pxd); in pure Python the
#: same sums run as numpy array operations (:func:`_sum_terms_numpy`, the same order of operations).
COMPILED = not __file__.endswith(".py")
#: The 6 outputs of a slab row (offsets added to a row's flat start).
_SIX = np.arange(6)


def _sum_terms(out, keys, wts, n_keys, n, n_main, end_mirror, dynamic,
               main, main_cell, main_alpha, main_beta, fa: float, fb: float,
               mirror, mirror_cell, mirror_alpha, mirror_beta, fbm: float,
               dyn, dyn_cell, dyn_alpha, fu: float) -> None:
    """``out[term, :] = sum of weight x slab row`` over the (``term * n + slab row``, weight) pairs
    in order (term 1, the dynamic row, only if ``dynamic``), each slab row interpolated in its cell:
    ``main``/``mirror`` bilinearly in (alpha, beta) (corner weights and order of
    :class:`~.tables.KeptLookup`: (1-a)(1-b), (1-a)b, a(1-b), ab), ``dyn`` linearly in alpha.
    ``*_cell`` the flat offset of the cell's lower corner, ``*_alpha``/``*_beta`` the strides of
    one alpha/beta step, ``fa``, ``fb``, ``fbm``, ``fu`` the located fractions. Types (C when
    compiled, ``t2_build_up.pxd``): ``out``, ``main``, ``mirror``, ``dyn`` float64 buffers
    (``array("d")``), ``keys`` an int32 buffer (``array("i")``) and ``wts`` a float64 buffer whose
    first ``n_keys`` entries are the pairs, the offsets and counts ints."""
    for i in range(6 * N_TERMS):
        out[i] = 0.0
    ga = 1.0 - fa
    w00, w01, w10, w11 = ga * (1.0 - fb), ga * fb, fa * (1.0 - fb), fa * fb
    x00, x01, x10, x11 = ga * (1.0 - fbm), ga * fbm, fa * (1.0 - fbm), fa * fbm
    gu = 1.0 - fu
    for k in range(n_keys):
        key = keys[k]
        w = wts[k]
        term = key // n
        row = key - term * n
        if term == 1 and not dynamic:
            continue
        o = 6 * term
        if row < n_main:
            c = main_cell + 6 * row
            for j in range(6):
                out[o + j] += w * (w00 * main[c + j] + w01 * main[c + main_beta + j]
                                   + w10 * main[c + main_alpha + j]
                                   + w11 * main[c + main_alpha + main_beta + j])
        elif row < end_mirror:
            c = mirror_cell + 6 * (row - n_main)
            for j in range(6):
                out[o + j] += w * (x00 * mirror[c + j] + x01 * mirror[c + mirror_beta + j]
                                   + x10 * mirror[c + mirror_alpha + j]
                                   + x11 * mirror[c + mirror_alpha + mirror_beta + j])
        else:
            c = dyn_cell + 6 * (row - end_mirror)
            for j in range(6):
                out[o + j] += w * (gu * dyn[c + j] + fu * dyn[c + dyn_alpha + j])


def _sum_terms_numpy(out, keys, wts, n_keys, n, n_main, end_mirror, dynamic,
                     main, main_cell, main_alpha, main_beta, fa: float, fb: float,
                     mirror, mirror_cell, mirror_alpha, mirror_beta, fbm: float,
                     dyn, dyn_cell, dyn_alpha, fu: float) -> None:
    """:func:`_sum_terms` as numpy array operations (the pure-Python path): each pair's interpolated
    slab row formed with the same products and sums in the same order, then added into its term row
    in the order of the pairs (``np.add.at`` is unbuffered and sequential), so the bits are those of
    the element loop that the compiled module runs."""
    key = np.frombuffer(keys, dtype=np.int32)[:n_keys].astype(np.intp)
    w = np.frombuffer(wts, dtype=np.float64)[:n_keys]
    term = key // n
    row = key - term * n
    if not dynamic:
        keep = term != 1
        w, term, row = w[keep], term[keep], row[keep]
    vals = np.empty((row.size, 6))
    ga = 1.0 - fa
    in_main = row < n_main
    in_dyn = row >= end_mirror
    in_mirror = ~(in_main | in_dyn)
    c = (main_cell + 6 * row[in_main])[:, None] + _SIX
    m = np.frombuffer(main, dtype=np.float64)
    vals[in_main] = w[in_main, None] * (ga * (1.0 - fb) * m[c] + ga * fb * m[c + main_beta]
                                        + fa * (1.0 - fb) * m[c + main_alpha]
                                        + fa * fb * m[c + main_alpha + main_beta])
    c = (mirror_cell + 6 * (row[in_mirror] - n_main))[:, None] + _SIX
    m = np.frombuffer(mirror, dtype=np.float64)
    vals[in_mirror] = w[in_mirror, None] * (ga * (1.0 - fbm) * m[c] + ga * fbm * m[c + mirror_beta]
                                            + fa * (1.0 - fbm) * m[c + mirror_alpha]
                                            + fa * fbm * m[c + mirror_alpha + mirror_beta])
    c = (dyn_cell + 6 * (row[in_dyn] - end_mirror))[:, None] + _SIX
    m = np.frombuffer(dyn, dtype=np.float64)
    vals[in_dyn] = w[in_dyn, None] * ((1.0 - fu) * m[c] + fu * m[c + dyn_alpha])
    rows = np.frombuffer(out, dtype=np.float64).reshape(N_TERMS, 6)
    rows[...] = 0.0
    np.add.at(rows, term, vals)
