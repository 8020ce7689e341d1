"""The pipeline's files: a reference written and read back is the same reference, and a case's
reference signature changes with everything the reference is made from."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from harness.comparison.hbm_reference import ReferenceSpec, Seed
from harness.comparison.pipeline import Case, reference_signature, write_if_changed
from harness.comparison.types import (
    Bifurcation,
    HbmBranch,
    HbmPoint,
    HbmReference,
    Projection,
    reference_from_json,
    reference_to_json,
)


def _reference() -> HbmReference:
    points = (HbmPoint(0.5, 0.1 + 1e-17, True, 0.0, -0.3, 0.4), HbmPoint(0.51, 1 / 3, None, 0.5, -0.2, 0.2))
    branch = HbmBranch(0, 1, "range start", "max_points", points, (Bifurcation("fold", 0.505, 0.25),))
    projections = (
        Projection("up", 3, 0.5, 1, True, 0.2, False, 0, 0.125),
        Projection("down", 4, 0.6, 2, False),
    )
    return HbmReference(8, (branch,), projections, {"points": 2, "seeds": 2})


def test_a_reference_read_back_from_its_json_is_the_same():
    ref = _reference()
    back = reference_from_json(json.loads(json.dumps(reference_to_json(ref))))
    assert back.branches == ref.branches and back.work == ref.work
    # NaN != NaN: the projection that did not converge compared field by field
    assert back.projections[0] == ref.projections[0]
    assert back.projections[1].converged is False and math.isnan(back.projections[1].amplitude)
    assert back.projections[1].stable is None and back.projections[1].branch is None


@dataclasses.dataclass(frozen=True)
class _Model:
    start_values: dict


def test_the_reference_signature_follows_spec_range_model_and_seeds():
    case = Case("c", None, None, Path("."), ReferenceSpec(), (0.2, 1.6))
    model, seeds = _Model({"mesh.backlash": 1e-4}), (Seed("up", 0, 0.5, 1, (1.0, 2.0)),)
    base = reference_signature(case, model, "h", seeds)
    assert reference_signature(case, model, "h", seeds) == base
    others = [
        reference_signature(
            dataclasses.replace(case, reference=ReferenceSpec(harmonics=7)), model, "h", seeds
        ),
        reference_signature(dataclasses.replace(case, omega_range=(0.2, 1.5)), model, "h", seeds),
        reference_signature(case, _Model({"mesh.backlash": 2e-4}), "h", seeds),
        reference_signature(case, model, "other hash", seeds),
        reference_signature(case, model, "h", (Seed("up", 0, 0.5, 1, (1.0, 2.5)),)),
    ]
    assert base not in others and len(set(others)) == len(others)


def test_a_file_that_holds_the_text_already_is_not_rewritten(tmp_path):
    path = tmp_path / "a" / "m.json"
    assert write_if_changed(path, "x\n")
    assert not write_if_changed(path, "x\n")
    assert write_if_changed(path, "y\n") and path.read_text() == "y\n"
