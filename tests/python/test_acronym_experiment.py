"""The pieces of the ACRONYM experiment that are not in the library: the antipodal baseline."""

from __future__ import annotations

import numpy as np
import pytest

from fgrasp.experiments.acronym import GRASPNET_MU, antipodal_mu


@pytest.mark.parametrize("tilt_deg", [0.0, 10.0, 25.0, 40.0, 55.0, 80.0])
def test_antipodal_mu_is_the_smallest_grid_value_whose_cone_holds_the_line(tilt_deg):
    # Contacts on the x axis; the normal at contact 0 tilted by tilt_deg from the line.
    t = np.radians(tilt_deg)
    contacts = np.array([[[0.02, 0.0, 0.0], [-0.02, 0.0, 0.0]]])
    normals = np.array([[[-np.cos(t), np.sin(t), 0.0], [1.0, 0.0, 0.0]]])
    passing = [mu for mu in GRASPNET_MU if np.arctan(mu) >= t]
    expected = min(passing) if passing else np.inf
    assert antipodal_mu(contacts, normals)[0] == expected


def test_outward_normals_and_missing_contacts_are_never_antipodal():
    contacts = np.array([[[0.02, 0, 0], [-0.02, 0, 0]], [[np.nan] * 3, [np.nan] * 3]])
    normals = np.array([[[1.0, 0, 0], [-1.0, 0, 0]], [[np.nan] * 3, [np.nan] * 3]])
    assert np.isinf(antipodal_mu(contacts, normals)).all()


def test_without_the_data_the_section_says_where_it_looked(tmp_path):
    from fgrasp.experiments.acronym import ACRONYM_LABELS, DATA_ENV

    p = {**ACRONYM_LABELS.params("quick"), "data": str(tmp_path / "none")}
    r = ACRONYM_LABELS.run(p, None)
    text = ACRONYM_LABELS.report(p, r, None)
    assert str(tmp_path / "none") in text and DATA_ENV in text
