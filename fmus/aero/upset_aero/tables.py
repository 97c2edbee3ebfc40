# cython: boundscheck=False, wraparound=False
"""Gridded n-D multilinear tables with shared pre-lookups (thesis end of section 3.4.3).

The thesis speeds up the real-time database by computing, once per evaluation,
the interval index and fraction of every input on every breakpoint vector
("pre-lookup"), and reusing them in every table indexed by that vector. This
module provides exactly that:

* :class:`Axis` - a named, strictly increasing breakpoint vector;
* :class:`PreLookup` - index/fraction of one value on one axis (bisect on
  Python floats, no numpy in the hot path);
* :class:`Table` - an n-D multilinear table whose data carry several stacked
  outputs on the same grid, so one interpolation returns e.g. all six
  coefficients. Each axis has an out-of-range policy (:class:`OutOfRange`);
* :class:`PreLookups` / :class:`SharedLookup` - one pre-lookup per variable and
  breakpoint vector, shared by every table read with that variable;
* :class:`TablePlan` - many tables as one flat evaluation plan: variables and outputs in fixed
  slots of two float64 buffers, every breakpoint vector located once per call (the hot path of
  a build-up read with constant slot numbers);
* :class:`SlotValues` - a read-only name -> value mapping over slots of such a buffer.

Compiled (``upset build``), ``tables.pxd`` makes the hot classes extension types with C fields;
array indexing in this module is unchecked there (``boundscheck``/``wraparound`` off, header
line), so the code indexes with non-negative indices only.

Interpolation is the standard multilinear (tensor-product linear) rule, the
same as MATLAB ``interpn``/Simulink n-D Lookup "Linear" and scipy's
``RegularGridInterpolator(method="linear")``; linear extrapolation continues
the edge interval's multilinear polynomial.
"""

from __future__ import annotations

import enum
import itertools
import operator
from array import array
from bisect import bisect_right
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np


class OutOfRange(enum.IntEnum):
    """What a table does with a value outside its breakpoints (per axis)."""

    HOLD = 0          #: hold the end value (fraction clipped to [0, 1])
    EXTRAPOLATE = 1   #: linear extrapolation of the edge interval
    CLIP_FLAG = 2     #: hold the end value and raise ``Table.flagged``


class TableError(ValueError):
    """A table or axis definition is inconsistent; the message names it."""


@dataclass(frozen=True, eq=False)
class Axis:
    """A named breakpoint vector (strictly increasing float64, at least 2 points)."""

    name: str
    breakpoints: np.ndarray

    def __post_init__(self) -> None:
        bp = np.asarray(self.breakpoints, dtype=np.float64).reshape(-1)
        if bp.size < 2:
            raise TableError(f"axis '{self.name}': needs at least 2 breakpoints, got {bp.size}")
        if not np.all(np.isfinite(bp)):
            raise TableError(f"axis '{self.name}': breakpoints must be finite")
        if not np.all(np.diff(bp) > 0.0):
            raise TableError(f"axis '{self.name}': breakpoints must be strictly increasing")
        bp.setflags(write=False)
        object.__setattr__(self, "breakpoints", bp)

    def __len__(self) -> int:
        return int(self.breakpoints.size)

    @property
    def lower(self) -> float:
        return float(self.breakpoints[0])

    @property
    def upper(self) -> float:
        return float(self.breakpoints[self.breakpoints.size - 1])


class PreLookup:
    """Interval index and fraction of one value on one :class:`Axis`.

    After :meth:`locate`, ``index`` is in ``[0, n-2]`` and ``fraction`` is
    ``(x - bp[index]) / (bp[index+1] - bp[index])``, *unclipped*: below the
    first breakpoint it is < 0 (index 0), above the last it is > 1 (index n-2).
    ``below``/``above`` tell whether x was outside the breakpoints.
    """

    __slots__ = ("axis", "n", "_bp", "_bpv", "_last", "_first", "_end", "index", "fraction", "below",
                 "above", "value")

    def __init__(self, axis: Axis) -> None:
        self.axis = axis
        self._bp: list[float] = [float(v) for v in axis.breakpoints]
        #: the breakpoints as a float64 buffer (compiled: compared and searched in C)
        self._bpv = array("d", self._bp)
        self.n = len(self._bp)
        self._last = self.n - 2
        self._first = self._bp[0]
        self._end = self._bp[self.n - 1]
        self.index = 0
        self.fraction = 0.0
        self.below = False
        self.above = False
        self.value = self._bp[0]

    def locate(self, x: float) -> None:
        """Find the interval of ``x`` (a finite float; NaN is rejected).

        Locating the value already located is free (the result is kept), which makes
        repeated pre-lookups of an unchanged input cheap; a value in the interval located last is
        found without a search. Compiled, this class is an extension
        type with C fields (``tables.pxd``).
        """
        if x == self.value:
            return
        if not (x == x):  # NaN
            raise TableError(f"axis '{self.axis.name}': cannot locate NaN")
        bp = self._bpv
        i = self.index
        if x < bp[i] or (i < self._last and x >= bp[i + 1]):    # not in the interval located last
            if COMPILED:        # bisect_right's search, in C
                lo_i, hi_i = 0, self.n
                while lo_i < hi_i:
                    mid = (lo_i + hi_i) // 2
                    if x < bp[mid]:
                        hi_i = mid
                    else:
                        lo_i = mid + 1
                i = lo_i - 1
            else:
                i = bisect_right(bp, x) - 1
            if i < 0:
                i = 0
            elif i > self._last:
                i = self._last
        self.below = x < self._first
        self.above = x > self._end
        lo = bp[i]
        self.index = i
        self.fraction = (x - lo) / (bp[i + 1] - lo)
        self.value = x


class Table:
    """n-D multilinear table with stacked outputs.

    ``data.shape == (len(axes[0]), ..., len(axes[n-1]), len(outputs))``.
    ``policy`` is one :class:`OutOfRange` for all axes or one per axis.
    Calling the table with one located :class:`PreLookup` per axis returns the
    interpolated outputs as a new ``(n_outputs,)`` array. After each call,
    ``flagged`` is True when a ``CLIP_FLAG`` axis was clipped, and
    ``outside`` is a bit mask (bit k = axis k) of the axes whose value was
    outside the breakpoints, whatever the policy.
    """

    def __init__(
        self,
        name: str,
        axes: Sequence[Axis],
        data: np.ndarray,
        policy: OutOfRange | Sequence[OutOfRange],
        outputs: Sequence[str],
    ) -> None:
        self.name = name
        self.axes = tuple(axes)
        self.outputs = tuple(outputs)
        ndim = len(self.axes)
        if ndim < 1:
            raise TableError(f"table '{name}': needs at least one axis")
        arr = np.array(data, dtype=np.float64)
        expected = tuple(len(a) for a in self.axes) + (len(self.outputs),)
        if arr.shape != expected:
            raise TableError(f"table '{name}': data shape {arr.shape} != axes x outputs {expected}")
        if not np.all(np.isfinite(arr)):
            raise TableError(f"table '{name}': data contain NaN or inf")
        if isinstance(policy, OutOfRange | int):
            policies = (OutOfRange(policy),) * ndim
        else:
            policies = tuple(OutOfRange(p) for p in policy)
            if len(policies) != ndim:
                raise TableError(f"table '{name}': {len(policies)} policies for {ndim} axes")
        self.policies = policies
        self._extrapolate = tuple(p == OutOfRange.EXTRAPOLATE for p in policies)
        self._flag = tuple(p == OutOfRange.CLIP_FLAG for p in policies)
        self.ndim = ndim
        self.n_outputs = len(self.outputs)
        arr.setflags(write=False)
        self.data = arr
        self._sizes = tuple(len(a) for a in self.axes)
        # Corner stack: for each cell (lower-corner index), the 2^n corner values,
        # so one basic index fetches the whole block (no fancy indexing).
        self._corners = self._corner_stack(arr, ndim)
        # Single-output tables: the corners also as Python tuples, interpolated in pure Python
        # (faster than a numpy call for one output).
        self._scalar_corners = ([tuple(c) for c in self._corners[:, :, 0].tolist()]
                                if arr.shape[ndim] == 1 else None)
        cell_shape = tuple(s - 1 for s in self._sizes)
        self._strides = tuple(int(np.prod(cell_shape[k + 1:], dtype=np.int64)) for k in range(ndim))
        self.flagged = False
        self.outside = 0

    @staticmethod
    def _corner_stack(arr: np.ndarray, ndim: int) -> np.ndarray:
        """(n_cells, 2^n, n_out): corner c (bits = upper/lower per axis, axis 0 most significant)."""
        sizes = arr.shape[:ndim]
        n_out = arr.shape[ndim]
        blocks = []
        for bits in itertools.product((0, 1), repeat=ndim):
            sl = tuple(slice(b, b + s - 1) for b, s in zip(bits, sizes, strict=True))
            blocks.append(arr[sl].reshape(-1, n_out))
        stacked = np.stack(blocks, axis=1)
        return np.ascontiguousarray(stacked)

    def __repr__(self) -> str:
        axes = " x ".join(f"{a.name}({len(a)})" for a in self.axes)
        return f"Table({self.name!r}: {axes} -> {list(self.outputs)})"

    def _fraction(self, k: int, pl: PreLookup) -> float:
        """Fraction on axis k after the axis policy; records flag/outside state."""
        f = pl.fraction
        if pl.below or pl.above:
            self.outside |= 1 << k
            if not self._extrapolate[k]:
                f = 0.0 if f < 0.0 else 1.0
                if self._flag[k]:
                    self.flagged = True
        return f

    def _mismatch(self, located: Sequence[PreLookup]) -> None:
        for k, pl in enumerate(located):
            if pl.n != self._sizes[k]:
                raise TableError(f"table '{self.name}': pre-lookup of axis '{pl.axis.name}' "
                                 f"does not match axis '{self.axes[k].name}'")

    def _cell_weights(self, located: Sequence[PreLookup]) -> tuple[int, tuple[float, ...] | list[float]]:
        """Cell index and corner weights after the axis policies; sets ``flagged``/``outside``."""
        ndim = self.ndim
        if len(located) != ndim:
            raise TableError(f"table '{self.name}': {len(located)} pre-lookups for {ndim} axes")
        self.flagged = False
        self.outside = 0
        sizes = self._sizes
        if ndim == 2:  # the common case, unrolled
            p0, p1 = located
            if p0.n != sizes[0] or p1.n != sizes[1]:
                self._mismatch(located)
            a = self._fraction(0, p0) if (p0.below or p0.above) else p0.fraction
            b = self._fraction(1, p1) if (p1.below or p1.above) else p1.fraction
            ga, gb = 1.0 - a, 1.0 - b
            return p0.index * self._strides[0] + p1.index, (ga * gb, ga * b, a * gb, a * b)
        if ndim == 1:
            p0 = located[0]
            if p0.n != sizes[0]:
                self._mismatch(located)
            a = self._fraction(0, p0) if (p0.below or p0.above) else p0.fraction
            return p0.index, (1.0 - a, a)
        if ndim == 3:
            p0, p1, p2 = located
            if p0.n != sizes[0] or p1.n != sizes[1] or p2.n != sizes[2]:
                self._mismatch(located)
            a = self._fraction(0, p0) if (p0.below or p0.above) else p0.fraction
            b = self._fraction(1, p1) if (p1.below or p1.above) else p1.fraction
            c = self._fraction(2, p2) if (p2.below or p2.above) else p2.fraction
            st = self._strides
            ga, gb, gc = 1.0 - a, 1.0 - b, 1.0 - c
            gg, gf, fg, ff = ga * gb, ga * b, a * gb, a * b
            return (p0.index * st[0] + p1.index * st[1] + p2.index,
                    (gg * gc, gg * c, gf * gc, gf * c, fg * gc, fg * c, ff * gc, ff * c))
        cell = 0
        fr = []
        strides = self._strides
        for k, pl in enumerate(located):
            if pl.n != sizes[k]:
                self._mismatch(located)
            fr.append(self._fraction(k, pl) if (pl.below or pl.above) else pl.fraction)
            cell += pl.index * strides[k]
        return cell, _weights(fr)

    def __call__(self, *located: PreLookup, out: np.ndarray | None = None) -> np.ndarray:
        """Interpolate at the located points (one PreLookup per axis, in axis order).

        ``out`` (optional): a contiguous float64 array of ``n_outputs`` to write into.
        """
        cell, weights = self._cell_weights(located)
        scalar = self._scalar_corners
        if scalar is not None:
            value = sum(map(operator.mul, weights, scalar[cell]))
            if out is None:
                return np.array((value,))
            out[0] = value
            return out
        if out is None:
            return np.dot(weights, self._corners[cell])
        return np.dot(weights, self._corners[cell], out=out)

    def kept_lookup(self, located: Sequence[PreLookup]) -> Callable[[], list[float]]:
        """A function returning the outputs at the values ``located`` holds, as a list of floats.

        The hot-path form of ``self(*located).tolist()`` (:class:`KeptLookup`): the same weights,
        each output summed over the corners left to right, without the argument checks and without
        ``flagged``/``outside``; the list is kept and returned again (do not modify it) while the
        values located on the axes are those of its lookup. The pre-lookups must match the axes
        (checked here once).
        """
        return KeptLookup(self, located).get

    def value(self, *located: PreLookup) -> float:
        """The first output as a Python float (fast path for single-output tables)."""
        cell, weights = self._cell_weights(located)
        scalar = self._scalar_corners
        if scalar is not None:
            return sum(map(operator.mul, weights, scalar[cell]))
        return float(np.dot(weights, self._corners[cell][:, 0]))

    def lookup_points(self, *values: np.ndarray) -> np.ndarray:
        """The output of a single-output table at many points (one coordinate array per axis).

        Bit-identical to ``lookup(*point)[0]`` at every point: the same interval search, fraction,
        axis policy, corner weights and left-to-right sum, on arrays (for building tables from
        tables: a per-point loop cost 0.4 s in every process that built the B-747 model).
        """
        if self._scalar_corners is None:
            raise TableError(f"table '{self.name}': lookup_points needs a single-output table")
        coords = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in values))
        if len(coords) != self.ndim:
            raise TableError(f"table '{self.name}': {len(coords)} coordinate arrays for {self.ndim} axes")
        cell = np.zeros(coords[0].shape, dtype=np.int64)
        fractions = []
        for k, (axis, x) in enumerate(zip(self.axes, coords, strict=True)):
            if np.isnan(x).any():
                raise TableError(f"axis '{axis.name}': cannot locate NaN")
            bp = axis.breakpoints
            i = np.searchsorted(bp, x, side="right") - 1
            outside = (i < 0) | (x > bp[bp.size - 1])
            i = np.clip(i, 0, len(bp) - 2)
            lo = bp[i]
            f = (x - lo) / (bp[i + 1] - lo)
            if not self._extrapolate[k]:
                f = np.where(outside, np.where(f < 0.0, 0.0, 1.0), f)
            fractions.append(f)
            cell += i * self._strides[k]
        corners = self._corners[cell, :, 0]
        total = np.zeros(cell.shape)
        for j, w in enumerate(_weights(fractions)):
            total = total + w * corners[..., j]
        return total

    def lookup(self, *values: float) -> np.ndarray:
        """Convenience: locate each value on its axis and interpolate."""
        located = []
        for axis, v in zip(self.axes, values, strict=True):
            pl = PreLookup(axis)
            pl.locate(float(v))
            located.append(pl)
        return self(*located)


#: True when this module runs as a Cython extension module (upset_aero_build.compile_core): the hot
#: loops then read the flat C arrays; the pure-Python form reads tuples of the same values.
COMPILED = not __file__.endswith(".py")


class KeptLookup:
    """One table interpolated at its located pre-lookups, the outputs kept while those do not change.

    The table is compiled once into a flat evaluation plan: its corner stack as one contiguous
    float64 array ``corners`` (cell, corner, output; row-major), the cell strides of its axes and
    their out-of-range policy as flags. :meth:`get` forms the corner weights of
    :meth:`Table._cell_weights` (1-3 axes unrolled) and sums each output over the corners left to
    right, in a typed loop when compiled (``tables.pxd``) and over tuples of the same values in pure
    Python: the same operations in the same order, so both give the same bits. Tables with more than
    three axes take :meth:`Table.__call__`.

    The hot callers call :meth:`update` and read :attr:`vals`, a float64 buffer (compiled: read at C
    level, no float objects made); :meth:`get` returns the outputs as a list.
    """

    __slots__ = ("table", "pls", "p0", "p1", "p2", "ndim", "n_out", "n_corners", "stride0", "stride1",
                 "ext0", "ext1", "ext2", "x0", "x1", "x2", "corners", "columns", "weights", "out", "used",
                 "located_n", "vals", "listed")

    def __init__(self, table: Table, located: Sequence[PreLookup]) -> None:
        pls = tuple(located)
        table._cell_weights(pls)               # raises on a count or size mismatch
        self.table = table
        self.pls = pls
        self.ndim = table.ndim
        self.n_out = table.n_outputs
        self.n_corners = 1 << table.ndim
        padded = pls + (None,) * 3
        self.p0, self.p1, self.p2 = padded[0], padded[1], padded[2]
        strides = table._strides + (0, 0)
        self.stride0, self.stride1 = strides[0], strides[1]
        ext = table._extrapolate + (False, False)
        self.ext0, self.ext1, self.ext2 = ext[0], ext[1], ext[2]
        nan = float("nan")
        self.x0 = self.x1 = self.x2 = nan      # located values of the last lookup (none yet)
        self.corners = array("d", table._corners.reshape(-1).tolist())
        # pure-Python form: per cell, per output, the tuple of its corner values
        self.columns = [tuple(tuple(col) for col in cell.T.tolist()) for cell in table._corners]
        self.weights = array("d", bytes(8 * self.n_corners))
        self.out: list = []
        #: the outputs of the last lookup (a float64 buffer) and whether :attr:`out` holds them as a list
        self.vals = array("d", bytes(8 * self.n_out))
        self.listed = True
        self.used = False
        self.located_n: tuple = ()             # located values of the last lookup, > 3 axes

    def get(self) -> list:
        """The outputs at the located values (a list of floats; kept while they do not change)."""
        self.update()
        if not self.listed:
            self.out = list(self.vals)
            self.listed = True
        return self.out

    def update(self) -> None:
        """:attr:`vals`: the outputs at the located values (recomputed where they changed)."""
        ndim = self.ndim
        if ndim == 2:
            self._get2()
        elif ndim == 1:
            self._get1()
        elif ndim == 3:
            self._get3()
        else:
            now = tuple([pl.value for pl in self.pls])
            if not self.used or now != self.located_n:
                self.out = self.table(*self.pls).tolist()
                self.vals = array("d", self.out)
                self.located_n = now
                self.used = True

    def _get1(self) -> None:
        p0 = self.p0
        x0 = p0.value
        if x0 == self.x0:
            return
        a = p0.fraction
        if (p0.below or p0.above) and not self.ext0:
            a = 0.0 if a < 0.0 else 1.0
        w = self.weights
        w[0] = 1.0 - a
        w[1] = a
        self._combine(p0.index)
        self.x0 = x0
        self.used = True

    def _get2(self) -> None:
        p0 = self.p0
        p1 = self.p1
        x0 = p0.value
        x1 = p1.value
        if x0 == self.x0 and x1 == self.x1:
            return
        a = p0.fraction
        if (p0.below or p0.above) and not self.ext0:
            a = 0.0 if a < 0.0 else 1.0
        b = p1.fraction
        if (p1.below or p1.above) and not self.ext1:
            b = 0.0 if b < 0.0 else 1.0
        ga = 1.0 - a
        gb = 1.0 - b
        w = self.weights
        w[0] = ga * gb
        w[1] = ga * b
        w[2] = a * gb
        w[3] = a * b
        self._combine(p0.index * self.stride0 + p1.index)
        self.x0 = x0
        self.x1 = x1
        self.used = True

    def _get3(self) -> None:
        p0 = self.p0
        p1 = self.p1
        p2 = self.p2
        x0 = p0.value
        x1 = p1.value
        x2 = p2.value
        if x0 == self.x0 and x1 == self.x1 and x2 == self.x2:
            return
        a = p0.fraction
        if (p0.below or p0.above) and not self.ext0:
            a = 0.0 if a < 0.0 else 1.0
        b = p1.fraction
        if (p1.below or p1.above) and not self.ext1:
            b = 0.0 if b < 0.0 else 1.0
        c = p2.fraction
        if (p2.below or p2.above) and not self.ext2:
            c = 0.0 if c < 0.0 else 1.0
        ga = 1.0 - a
        gb = 1.0 - b
        gc = 1.0 - c
        gg = ga * gb
        gf = ga * b
        fg = a * gb
        ff = a * b
        w = self.weights
        w[0] = gg * gc
        w[1] = gg * c
        w[2] = gf * gc
        w[3] = gf * c
        w[4] = fg * gc
        w[5] = fg * c
        w[6] = ff * gc
        w[7] = ff * c
        self._combine(p0.index * self.stride0 + p1.index * self.stride1 + p2.index)
        self.x0 = x0
        self.x1 = x1
        self.x2 = x2
        self.used = True

    def _combine(self, cell) -> None:
        """:attr:`vals`: each output of cell number ``cell`` (an int), the sum over its corners of
        weight x value, left to right."""
        n_out = self.n_out
        n_corners = self.n_corners
        w = self.weights
        self.listed = False
        if COMPILED:
            corners = self.corners
            vals = self.vals
            base = cell * n_corners * n_out
            for j in range(n_out):
                acc = 0.0
                k = base + j
                for i in range(n_corners):
                    acc += w[i] * corners[k]
                    k += n_out
                vals[j] = acc
            return
        columns = self.columns[cell]
        if n_corners == 4:
            w0, w1, w2, w3 = w
            self.vals = array("d", [w0 * c0 + w1 * c1 + w2 * c2 + w3 * c3 for c0, c1, c2, c3 in columns])
        elif n_corners == 2:
            w0, w1 = w
            self.vals = array("d", [w0 * c0 + w1 * c1 for c0, c1 in columns])
        else:
            weights = w.tolist()
            self.vals = array("d", [sum(map(operator.mul, weights, col)) for col in columns])


def _weights(fr: list) -> list:
    """Multilinear corner weights, axis 0 the most significant corner bit; ``fr`` holds one fraction
    per axis, floats or arrays of them (:meth:`Table.lookup_points`)."""
    n = len(fr)
    if n == 1:
        f = fr[0]
        return [1.0 - f, f]
    if n == 2:
        a, b = fr
        ga, gb = 1.0 - a, 1.0 - b
        return [ga * gb, ga * b, a * gb, a * b]
    if n == 3:
        a, b, c = fr
        ga, gb, gc = 1.0 - a, 1.0 - b, 1.0 - c
        gg, gf, fg, ff = ga * gb, ga * b, a * gb, a * b
        return [gg * gc, gg * c, gf * gc, gf * c, fg * gc, fg * c, ff * gc, ff * c]
    if n == 4:
        a = fr[0]
        inner = _weights(fr[1:])
        ga = 1.0 - a
        return [ga * w for w in inner] + [a * w for w in inner]
    return _weights_generic(fr)


def _weights_generic(fr: list) -> list:
    """Any dimension: built from the last axis up, so axis 0 is the most significant bit."""
    weights = [1.0]
    for f in reversed(fr):
        g = 1.0 - f
        weights = [w * g for w in weights] + [w * f for w in weights]
    return weights


def union_breakpoints(*axes: Axis) -> np.ndarray:
    """Sorted union of breakpoint vectors (a grid on which each is exactly representable)."""
    return np.unique(np.concatenate([a.breakpoints for a in axes]))


def resample_linear(axis: Axis, data: np.ndarray, new_breakpoints: np.ndarray, along: int = 0) -> np.ndarray:
    """Values of a table linearly interpolated/extrapolated along one axis onto new breakpoints.

    When ``new_breakpoints`` contains every old breakpoint, the piecewise-linear
    function (with its linear extrapolation) is reproduced exactly by linear
    interpolation on the new grid, inside and outside.
    """
    moved = np.moveaxis(np.asarray(data, dtype=np.float64), along, 0)
    pl = PreLookup(axis)
    out = np.empty((len(new_breakpoints),) + moved.shape[1:])
    for k, x in enumerate(new_breakpoints):
        pl.locate(float(x))
        f = pl.fraction
        out[k] = (1.0 - f) * moved[pl.index] + f * moved[pl.index + 1]
    return np.moveaxis(out, 0, along)


class PreLookups:
    """One :class:`PreLookup` per (variable, breakpoint vector), so a variable is located once per
    evaluation on each breakpoint vector its tables use (thesis end of 3.4.3)."""

    def __init__(self) -> None:
        self._by_key: dict[tuple[str, bytes], PreLookup] = {}
        self._by_name: dict[str, list[PreLookup]] = {}

    def get(self, name: str, axis: Axis) -> PreLookup:
        """The pre-lookup of variable ``name`` on ``axis``'s breakpoints (made on first use)."""
        key = (name, axis.breakpoints.tobytes())
        pl = self._by_key.get(key)
        if pl is None:
            pl = self._by_key[key] = PreLookup(axis)
            self._by_name.setdefault(name, []).append(pl)
        return pl

    def set(self, name: str, value: float) -> None:
        """Locate ``value`` on every breakpoint vector of variable ``name``."""
        for pl in self._by_name[name]:
            pl.locate(value)

    def group(self, name: str) -> list:
        """The pre-lookups of variable ``name``, as the list that pre-lookups made later for it join:
        what :meth:`set` locates, for :func:`locate_group` (a caller holds it instead of the name)."""
        return self._by_name.setdefault(name, [])


def locate_group(group: list, value: float) -> None:
    """Locate ``value`` on every pre-lookup of ``group`` (:meth:`PreLookups.group`): :meth:`PreLookups.set`
    without finding the variable by its name."""
    for pl in group:
        pl.locate(value)


class SharedLookup:
    """A table whose axes read the shared pre-lookups of named variables (:class:`PreLookups`)."""

    def __init__(self, table: Table, variables: tuple[str, ...], registry: PreLookups) -> None:
        self.table = table
        self.pls = [registry.get(v, a) for v, a in zip(variables, table.axes, strict=True)]
        self.kept = KeptLookup(table, self.pls)
        #: ``get() -> list[float]``: the outputs at the located values (:class:`KeptLookup`;
        #: do not modify the list: it is kept while the located values do not change)
        self.get = self.kept.get

    def __call__(self) -> list[float]:
        return self.get()

    @property
    def used(self) -> bool:
        """Looked up at least once."""
        return self.kept.used


def stack_tables(name: str, tables: Sequence[Table], policy: OutOfRange | Sequence[OutOfRange]) -> Table:
    """Tables on identical axes as one table with their outputs side by side."""
    first = tables[0]
    for t in tables[1:]:
        pairs = zip(first.axes, t.axes, strict=True)
        if any(not np.array_equal(a.breakpoints, b.breakpoints) for a, b in pairs):
            raise TableError(f"cannot stack {t.name} with {first.name}: different breakpoints")
    return Table(name, first.axes, np.concatenate([t.data for t in tables], axis=-1), policy,
                 sum((t.outputs for t in tables), ()))


class TablePlan:
    """Tables on shared variables as one flat evaluation plan (thesis end of 3.4.3, in C arrays).

    Built once: :meth:`add_group` registers a table, the variable slot read on each of its axes,
    the value slot each of its outputs is written to, and the phase it is looked up in;
    :meth:`finish` freezes the plan. Per call, the caller writes the inputs into
    :attr:`variables` (float64 buffer, one slot per variable) and calls :meth:`run` for a phase:
    every breakpoint vector of the phase is located once on its variable (as
    :meth:`PreLookup.locate`), and every table of the phase whose located values changed since its
    last lookup writes its outputs into :attr:`values` (float64 buffer), with the corner weights
    of :meth:`Table._cell_weights` (1-3 axes) summed over the corners left to right from 0.0, as
    :class:`KeptLookup`'s compiled loop. Axes that extrapolate continue the edge cell; every
    other policy holds (CLIP_FLAG's flag is not kept).

    All tables' corner stacks lie in one contiguous buffer, the axes' breakpoints in another, and
    the axes' (index, fraction) and the tables' layout in C int/double arrays, so compiled
    (``tables.pxd``) a call does no Python-object work but the NaN error.
    """

    #: corner weights of one table (2^3: tables of at most three axes)
    MAX_AXES = 3

    def __init__(self, variable_names: Sequence[str], n_values: int) -> None:
        self.variable_names = tuple(variable_names)
        self.n_values = int(n_values)
        #: input buffer: one float64 per variable (``variable_names`` order)
        self.variables = array("d", bytes(8 * len(self.variable_names)))
        #: output buffer: one float64 per value slot
        self.values = array("d", bytes(8 * self.n_values))
        self.axis_names: list[str] = []
        self._axis_key: dict[tuple[int, bytes], int] = {}
        self._bp: list[float] = []
        self._ax: list[list[int]] = []          # per axis: breakpoint offset, count, variable slot
        self._groups: list[_PlanGroup] = []
        self._corners: list[float] = []
        self.n_phases = 0
        self.finished = False

    # ------------------------------------------------------------------ building

    def _axis_id(self, variable: int, axis: Axis) -> int:
        key = (variable, axis.breakpoints.tobytes())
        if key not in self._axis_key:
            self._axis_key[key] = len(self._ax)
            self._ax.append([len(self._bp), len(axis), variable])
            self._bp.extend(float(b) for b in axis.breakpoints)
            self.axis_names.append(f"{self.variable_names[variable]} ({axis.name})")
        return self._axis_key[key]

    def add_group(self, table: Table, variables: Sequence[int], slots: Sequence[int], phase: int) -> None:
        """Look ``table`` up in ``phase`` with axis k on variable slot ``variables[k]``, output j
        written to value slot ``slots[j]``."""
        if self.finished:
            raise TableError(f"table '{table.name}': the plan is finished")
        if not 1 <= table.ndim <= self.MAX_AXES:
            raise TableError(f"table '{table.name}': a plan takes 1-{self.MAX_AXES} axes, not {table.ndim}")
        if len(variables) != table.ndim:
            raise TableError(f"table '{table.name}': {len(variables)} variables for {table.ndim} axes")
        if len(slots) != table.n_outputs:
            raise TableError(f"table '{table.name}': {len(slots)} value slots for {table.n_outputs} outputs")
        for var in variables:
            if not 0 <= var < len(self.variable_names):
                raise TableError(f"table '{table.name}': variable slot {var} is not in the plan")
        for slot in slots:
            if not 0 <= slot < self.n_values:
                raise TableError(f"table '{table.name}': value slot {slot} is not in the plan")
        axes = [self._axis_id(var, axis) for var, axis in zip(variables, table.axes, strict=True)]
        self._groups.append(_PlanGroup(table, axes, [int(s) for s in slots], len(self._corners), phase))
        self._corners.extend(table._corners.reshape(-1).tolist())
        self.n_phases = max(self.n_phases, phase + 1)

    def finish(self) -> None:
        """Freeze the plan into its flat arrays (the layout below, read by :meth:`run`)."""
        m = self.MAX_AXES
        n_groups = len(self._groups)
        self.bp = array("d", self._bp)
        self.ax_start = array("i", [a[0] for a in self._ax])
        self.ax_last = array("i", [a[1] - 2 for a in self._ax])      # last interval index
        self.ax_var = array("i", [a[2] for a in self._ax])
        # located state of each axis, as a fresh PreLookup: at its first breakpoint
        self.ax_value = array("d", [self._bp[a[0]] for a in self._ax])
        self.ax_index = array("i", bytes(4 * len(self._ax)))
        self.ax_fraction = array("d", bytes(8 * len(self._ax)))
        self.ax_outside = array("i", bytes(4 * len(self._ax)))
        groups = self._groups
        self.g_ndim = array("i", [g.ndim for g in groups])
        self.g_axis = array("i", [a for g in groups for a in _padded(g.axes, m)])
        self.g_ext = array("i", [e for g in groups for e in _padded(g.extrapolate, m)])
        self.g_stride = array("i", [s for g in groups for s in _padded(g.strides, m)])
        self.g_corner0 = array("i", [g.corner0 for g in groups])
        self.g_nout = array("i", [g.n_out for g in groups])
        self.g_slot0 = array("i", list(itertools.accumulate((g.n_out for g in groups), initial=0)))
        self.g_slots = array("i", [s for g in groups for s in g.slots])
        self.g_last = array("d", [float("nan")] * (m * n_groups))    # located values of the last lookup
        self.g_count = array("i", bytes(4 * n_groups))                # lookups of each table
        self._filled = array("i", [-1] * n_groups)                    # g_count at the last fill_dict
        self.corners = array("d", self._corners)
        self.weights = array("d", bytes(8 * (1 << m)))
        # phases: their axes (in order of first use) and groups, as ranges of two index arrays
        ph_axes: list[int] = []
        ph_groups: list[int] = []
        self.ph_axis0 = array("i", [0] * (self.n_phases + 1))
        self.ph_group0 = array("i", [0] * (self.n_phases + 1))
        for ph in range(self.n_phases):
            members = [k for k, g in enumerate(groups) if g.phase == ph]
            ph_axes.extend(dict.fromkeys(a for k in members for a in groups[k].axes))
            ph_groups.extend(members)
            self.ph_axis0[ph + 1] = len(ph_axes)
            self.ph_group0[ph + 1] = len(ph_groups)
        self.ph_axes = array("i", ph_axes)
        self.ph_groups = array("i", ph_groups)
        #: pure-Python form of the corner sums: per group and cell, per output the tuple of its corners
        self.columns = [[tuple(tuple(col) for col in cell.T.tolist()) for cell in g.table._corners]
                        for g in groups]
        self._uncompiled_axes = [list(ph_axes[self.ph_axis0[ph]:self.ph_axis0[ph + 1]])
                                 for ph in range(self.n_phases)]
        self._uncompiled_groups = [[(k, groups[k].ndim, *_padded(groups[k].axes, 2)[:2],
                                     *_padded(groups[k].extrapolate, 2)[:2], groups[k].strides[0],
                                     self.columns[k], tuple(groups[k].slots))
                                    for k in ph_groups[self.ph_group0[ph]:self.ph_group0[ph + 1]]]
                                   for ph in range(self.n_phases)]
        self.finished = True
    # ------------------------------------------------------------------ evaluation

    def run(self, phase) -> None:
        """Locate the axes of phase ``phase`` (an int) on :attr:`variables` and look up its tables
        into :attr:`values` (the private steps take int axis, table and cell numbers)."""
        if not COMPILED:
            self._run_uncompiled(phase)
            return
        ph_axes = self.ph_axes
        ph_groups = self.ph_groups
        for k in range(self.ph_axis0[phase], self.ph_axis0[phase + 1]):
            self._locate(ph_axes[k])
        for k in range(self.ph_group0[phase], self.ph_group0[phase + 1]):
            self._lookup(ph_groups[k])

    def _run_uncompiled(self, phase) -> None:
        """:meth:`run` in pure Python: the same steps and arithmetic as the typed path, with the
        unchanged-value tests inline and the 1-2 axis tables unrolled over local names (tables of
        three axes take :meth:`_lookup`)."""
        variables = self.variables
        ax_var = self.ax_var
        ax_value = self.ax_value
        for a in self._uncompiled_axes[phase]:
            if variables[ax_var[a]] != ax_value[a]:
                self._locate(a)
        ax_index = self.ax_index
        ax_fraction = self.ax_fraction
        ax_outside = self.ax_outside
        last = self.g_last
        values = self.values
        count = self.g_count
        for g, ndim, a0, a1, e0, e1, stride0, columns, slots in self._uncompiled_groups[phase]:
            m3 = 3 * g
            x0 = ax_value[a0]
            if ndim == 2:
                x1 = ax_value[a1]
                if x0 == last[m3] and x1 == last[m3 + 1]:
                    continue
                a = ax_fraction[a0]
                if ax_outside[a0] and not e0:
                    a = 0.0 if a < 0.0 else 1.0
                b = ax_fraction[a1]
                if ax_outside[a1] and not e1:
                    b = 0.0 if b < 0.0 else 1.0
                ga = 1.0 - a
                gb = 1.0 - b
                w0 = ga * gb
                w1 = ga * b
                w2 = a * gb
                w3 = a * b
                last[m3] = x0
                last[m3 + 1] = x1
                out = [0.0 + w0 * c0 + w1 * c1 + w2 * c2 + w3 * c3
                       for c0, c1, c2, c3 in columns[ax_index[a0] * stride0 + ax_index[a1]]]
            elif ndim == 1:
                if x0 == last[m3]:
                    continue
                a = ax_fraction[a0]
                if ax_outside[a0] and not e0:
                    a = 0.0 if a < 0.0 else 1.0
                w0 = 1.0 - a
                last[m3] = x0
                out = [0.0 + w0 * c0 + a * c1 for c0, c1 in columns[ax_index[a0]]]
            else:
                self._lookup(g)
                continue
            count[g] += 1
            for _ in map(values.__setitem__, slots, out):   # each output into its slot
                pass

    def fill_dict(self, target: dict, names: list) -> None:
        """Write into ``target`` the outputs of every table looked up since the last fill, under
        their names (``names[g][j]``: output j of table g, the order of :meth:`add_group`)."""
        count = self.g_count
        filled = self._filled
        values = self.values
        for g in range(len(names)):
            if count[g] != filled[g]:
                slot0 = self.g_slot0[g]
                group_names = names[g]
                for j in range(self.g_nout[g]):
                    target[group_names[j]] = values[self.g_slots[slot0 + j]]
                filled[g] = count[g]

    def _locate(self, a) -> None:
        """Interval index and unclipped fraction of axis ``a`` at its variable (PreLookup.locate)."""
        x = self.variables[self.ax_var[a]]
        if x == self.ax_value[a]:
            return
        if not (x == x):  # NaN
            raise TableError(f"axis '{self.axis_names[a]}': cannot locate NaN")
        bp = self.bp
        start = self.ax_start[a]
        last = self.ax_last[a]
        i = self.ax_index[a]
        if x < bp[start + i] or (i < last and x >= bp[start + i + 1]):   # not in the interval located last
            lo = 0
            hi = last + 2
            while lo < hi:           # bisect_right on the axis' breakpoints
                mid = (lo + hi) // 2
                if x < bp[start + mid]:
                    hi = mid
                else:
                    lo = mid + 1
            i = lo - 1
            if i < 0:
                i = 0
            elif i > last:
                i = last
        self.ax_outside[a] = 1 if (x < bp[start] or x > bp[start + last + 1]) else 0
        lo_value = bp[start + i]
        self.ax_index[a] = i
        self.ax_fraction[a] = (x - lo_value) / (bp[start + i + 1] - lo_value)
        self.ax_value[a] = x

    def _held_fraction(self, a, extrapolate) -> float:
        """The located fraction of axis ``a`` after the axis policy (Table._fraction, flags not kept)."""
        f = self.ax_fraction[a]
        if self.ax_outside[a] and not extrapolate:
            f = 0.0 if f < 0.0 else 1.0
        return f

    def _lookup(self, g) -> None:
        """Table ``g``'s outputs into their value slots, if the values located on its axes changed."""
        m3 = 3 * g
        ndim = self.g_ndim[g]
        last = self.g_last
        a0 = self.g_axis[m3]
        x0 = self.ax_value[a0]
        w = self.weights
        if ndim == 2:
            a1 = self.g_axis[m3 + 1]
            x1 = self.ax_value[a1]
            if x0 == last[m3] and x1 == last[m3 + 1]:
                return
            a = self._held_fraction(a0, self.g_ext[m3])
            b = self._held_fraction(a1, self.g_ext[m3 + 1])
            ga = 1.0 - a
            gb = 1.0 - b
            w[0] = ga * gb
            w[1] = ga * b
            w[2] = a * gb
            w[3] = a * b
            cell = self.ax_index[a0] * self.g_stride[m3] + self.ax_index[a1]
            last[m3 + 1] = x1
        elif ndim == 1:
            if x0 == last[m3]:
                return
            a = self._held_fraction(a0, self.g_ext[m3])
            w[0] = 1.0 - a
            w[1] = a
            cell = self.ax_index[a0]
        else:
            a1 = self.g_axis[m3 + 1]
            a2 = self.g_axis[m3 + 2]
            x1 = self.ax_value[a1]
            x2 = self.ax_value[a2]
            if x0 == last[m3] and x1 == last[m3 + 1] and x2 == last[m3 + 2]:
                return
            a = self._held_fraction(a0, self.g_ext[m3])
            b = self._held_fraction(a1, self.g_ext[m3 + 1])
            c = self._held_fraction(a2, self.g_ext[m3 + 2])
            ga = 1.0 - a
            gb = 1.0 - b
            gc = 1.0 - c
            gg = ga * gb
            gf = ga * b
            fg = a * gb
            ff = a * b
            w[0] = gg * gc
            w[1] = gg * c
            w[2] = gf * gc
            w[3] = gf * c
            w[4] = fg * gc
            w[5] = fg * c
            w[6] = ff * gc
            w[7] = ff * c
            cell = (self.ax_index[a0] * self.g_stride[m3] + self.ax_index[a1] * self.g_stride[m3 + 1]
                    + self.ax_index[a2])
            last[m3 + 1] = x1
            last[m3 + 2] = x2
        last[m3] = x0
        self.g_count[g] += 1
        self._combine(g, cell, 1 << ndim)

    def _combine(self, g, cell, n_corners) -> None:
        """Each output of table ``g`` at cell ``cell``: 0.0 plus weight x corner value, corner by
        corner left to right, written to its value slot."""
        n_out = self.g_nout[g]
        slot0 = self.g_slot0[g]
        if COMPILED:     # the buffers read as fields (no memoryview copies)
            base = self.g_corner0[g] + cell * n_corners * n_out
            for j in range(n_out):
                acc = 0.0
                k = base + j
                for i in range(n_corners):
                    acc += self.weights[i] * self.corners[k]
                    k += n_out
                self.values[self.g_slots[slot0 + j]] = acc
            return
        slots = self.g_slots
        values = self.values
        w = self.weights
        columns = self.columns[g][cell]
        if n_corners == 4:
            w0, w1, w2, w3 = w[0], w[1], w[2], w[3]
            out = [0.0 + w0 * c0 + w1 * c1 + w2 * c2 + w3 * c3 for c0, c1, c2, c3 in columns]
        elif n_corners == 2:
            w0, w1 = w[0], w[1]
            out = [0.0 + w0 * c0 + w1 * c1 for c0, c1 in columns]
        else:
            out = []
            for col in columns:
                acc = 0.0
                for i in range(n_corners):
                    acc += w[i] * col[i]
                out.append(acc)
        for j in range(n_out):
            values[slots[slot0 + j]] = out[j]


def _padded(items: Sequence[int], n: int) -> list[int]:
    """``items`` as ints, padded with 0 to length ``n``."""
    return [int(x) for x in items] + [0] * (n - len(items))


class _PlanGroup:
    """One table of a :class:`TablePlan` while it is built: its axis ids, value slots, policies."""

    def __init__(self, table: Table, axes: list[int], slots: list[int], corner0: int, phase: int) -> None:
        self.table = table
        self.ndim = table.ndim
        self.axes = axes
        self.slots = slots
        self.corner0 = corner0
        self.n_out = table.n_outputs
        self.strides = list(table._strides)
        self.extrapolate = [int(e) for e in table._extrapolate]
        self.phase = phase


class SlotValues(Mapping):
    """Read-only mapping name -> current value of a float64 buffer slot (``TablePlan`` buffers):
    the convenience view of figures, tests and callers that read by name."""

    def __init__(self, buffer: array, slots: dict[str, int]) -> None:
        self._buffer = buffer
        self._slots = dict(slots)

    def __getitem__(self, name: str) -> float:
        return self._buffer[self._slots[name]]

    def __iter__(self):
        return iter(self._slots)

    def __len__(self) -> int:
        return len(self._slots)

    def slot(self, name: str) -> int:
        """The buffer slot of ``name``."""
        return self._slots[name]
