"""The installed distribution: its name (the registry's `acrl` is another
package), licenses, metadata, and what it ships."""

import importlib.metadata as md
from pathlib import Path

import acrl

DIST = "acrl-reference"


def test_the_distribution_is_acrl_reference_with_its_licenses_and_metadata():
    dist = md.distribution(DIST)
    meta = dist.metadata
    assert meta["Name"] == DIST and meta["Version"] == acrl.__version__
    assert meta["License-Expression"] == "MIT OR Apache-2.0"
    assert {"LICENSE-MIT", "LICENSE-APACHE"} <= set(meta.get_all("License-File"))
    shipped = {Path(str(f)).name for f in dist.files}
    assert {"LICENSE-MIT", "LICENSE-APACHE", "py.typed", "_acrl.pyi"} <= shipped
    urls = dict(u.split(", ", 1) for u in meta.get_all("Project-URL"))
    assert urls["Paper"] == "https://doi.org/10.1109/ACC.2012.6315022"
    assert "acrl-reference" in meta["Description"] and meta["Description-Content-Type"].startswith("text/markdown")
    # The module comes from this distribution, not the registry's unrelated `acrl`.
    assert DIST in md.packages_distributions()["acrl"]
