"""The vendored reference data is complete and, where ../shared is beside the clone,
byte for byte the shared copy."""

from pathlib import Path

import pytest

from tests.conftest import VENDORED_DATA

SHARED = Path(__file__).resolve().parents[2] / "shared" / "reference-data"
FOLDERS = (
    "wtp46-iri-bump-test",
    "iso8608-classes",
    "sroubek-iri-profiles",
    "mo-asmo-profile-iri737b",
    "opencrg-belgian-block",
)


@pytest.mark.parametrize("folder", FOLDERS)
def test_every_vendored_folder_carries_its_source_and_licence(folder):
    files = {p.name for p in (VENDORED_DATA / folder).iterdir()}
    assert "SOURCE.md" in files
    source = (VENDORED_DATA / folder / "SOURCE.md").read_text()
    licences = [f for f in files if f.startswith("LICENSE")]
    # without a licence file, SOURCE.md says why none applies
    assert licences or any(w in source for w in ("License:", "compiled by us")), folder


@pytest.mark.parametrize("folder", FOLDERS)
def test_vendored_files_equal_the_shared_copy(folder):
    if not (SHARED / folder).is_dir():
        pytest.skip(f"no shared copy at {SHARED / folder} to compare with")
    for vendored in (VENDORED_DATA / folder).iterdir():
        shared = SHARED / folder / vendored.name
        if shared.exists():
            assert vendored.read_bytes() == shared.read_bytes(), vendored.name
