"""The ``line`` preset draws today's images, byte for byte.

``tests/data/golden_line.json`` holds SHA-256 digests of images rendered by the
renderer *before* the style model existed, from its default keywords (every
mode, every bundled mesh, two views, and twelve non-default keyword cases);
``tools/golden_line.py`` defines the cases and wrote the file.  Here the same
cases are rendered with ``style="line"`` (plus the same keywords as style
overrides) and must give identical bytes.
"""

from __future__ import annotations

import importlib.util
import json

import pytest
from conftest import ROOT

pytestmark = [pytest.mark.gl, pytest.mark.slow]

_spec = importlib.util.spec_from_file_location("golden_line", ROOT / "tools" / "golden_line.py")
golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden)


def test_line_preset_is_byte_identical_to_the_old_defaults():
    import inkedu

    ref = json.loads(golden.GOLDEN.read_text())
    assert tuple(ref["size"]) == golden.SIZE
    with inkedu.InkRenderer(*golden.SIZE) as r:
        got = golden.render_all(lambda mesh, mode, cam, kw: r.render(mesh, mode=mode, camera=cam,
                                                                     style="line", **kw))
    assert set(got) == set(ref["hashes"]) and len(got) == 110
    differ = sorted(k for k in ref["hashes"] if got[k] != ref["hashes"][k])
    assert not differ, f"{len(differ)} of {len(got)} images changed, e.g. {differ[:5]}"


def test_the_digest_sees_a_one_pixel_change():
    import numpy as np

    a = np.zeros((4, 4, 3), np.uint8)
    b = a.copy()
    b[1, 2, 0] = 1
    assert golden.digest(a) != golden.digest(b)
    assert golden.digest(a) != golden.digest(a.reshape(8, 2, 3))
