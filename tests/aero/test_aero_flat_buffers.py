"""The aero hot path's flat float64 buffers against the forms they replace.

The variants turn rows from body to stability axes on buffers (``state.to_stability_rows``) and
blend with the float forms of the pseudo codes (``pseudo_codes.*_scalar``); both must give the
bits of ``upset_common.frames.body_to_stability_coefficients`` and of the generic pseudo codes
(the offline grids' functions) for every input. ``AeroResult``'s arrays are views of its one
buffer, and the aero facade's outputs follow its layout.
"""

from __future__ import annotations

from array import array

import numpy as np
import pytest

from upset_aero.model import AeroResult
from upset_aero.pseudo_codes import (
    blend_weight,
    blend_weight_scalar,
    pseudo_code_1,
    pseudo_code_1_scalar,
    pseudo_code_2,
    pseudo_code_2_scalar,
    pseudo_code_3,
    pseudo_code_3_scalar,
)
from upset_aero.state import to_stability_rows
from upset_aero.variants import GROUPS
from upset_common.frames import body_to_stability_coefficients


def test_buffer_transform_equals_the_frames_transform_bit_for_bit():
    """to_stability_rows gives the bits of body_to_stability_coefficients (eqs 3.15-3.20), row by row."""
    rng = np.random.default_rng(3)
    body = rng.normal(size=(10, 6))
    src = array("d", body.reshape(-1).tolist())
    for alpha in rng.uniform(-0.5, 1.6, 20):
        ca, sa = float(np.cos(alpha)), float(np.sin(alpha))
        dst = array("d", bytes(8 * 60))
        to_stability_rows(src, 0, dst, 0, 10, ca, sa)
        for k, row in enumerate(body.tolist()):
            assert dst[6 * k:6 * k + 6].tolist() == body_to_stability_coefficients(row, ca, sa)


@pytest.mark.parametrize("seed", [0, 1])
def test_scalar_pseudo_codes_equal_the_generic_ones_bit_for_bit(seed):
    """The float forms of Pseudo Codes #1-#3 and the blend weight equal the generic (array) forms."""
    rng = np.random.default_rng(seed)
    n = 200
    ff, fb = rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 1.0, n)
    c = rng.normal(size=(4, n))
    slopes = np.concatenate([rng.normal(size=(2, n - 2)), np.zeros((2, 2))], axis=1)
    x = rng.uniform(-5.0, 30.0, n)
    np.testing.assert_array_equal([blend_weight_scalar(v, 5.0, 15.0) for v in x.tolist()],
                                  blend_weight(x, (5.0, 15.0)))
    np.testing.assert_array_equal([pseudo_code_1_scalar(*a) for a in zip(ff.tolist(), *c[:2].tolist())],
                                  pseudo_code_1(ff, c[0], c[1]))
    np.testing.assert_array_equal([pseudo_code_2_scalar(*a) for a in zip(ff.tolist(), fb.tolist(),
                                                                          *c.tolist())],
                                  pseudo_code_2(ff, fb, *c))
    np.testing.assert_array_equal([pseudo_code_3_scalar(*a, 2.0, 4.0) for a in zip(*slopes.tolist(),
                                                                                    *c[:2].tolist())],
                                  pseudo_code_3(slopes[0], slopes[1], c[0], c[1], (2.0, 4.0)))


def test_result_arrays_are_views_of_its_buffer_in_the_facade_output_order():
    """AeroResult.values holds coefficients, forces, moments and breakdown in the aero facade's
    OUTPUT_NAMES order; the arrays read and write it."""
    from upset_aero_fmu import N_REAL_OUTPUTS, OUTPUT_NAMES

    res = AeroResult()
    res.values[:] = array("d", [float(i) for i in range(len(res.values))])
    names = dict(zip(OUTPUT_NAMES, res.values[:N_REAL_OUTPUTS].tolist(), strict=True))
    assert [names[c] for c in ("CL", "CD", "CY", "Cl", "Cm", "Cn")] == res.coefficients.tolist()
    assert [names[f] for f in ("fx", "fy", "fz")] == res.forces.tolist()
    assert [names[m] for m in ("mx", "my", "mz")] == res.moments.tolist()
    assert [names[f"Cn_{g}"] for g in GROUPS] == res.breakdown[:, 5].tolist()
    res.breakdown[3, 2] = -1.5
    assert names != dict(zip(OUTPUT_NAMES, res.values[:N_REAL_OUTPUTS].tolist(), strict=True))
