"""The vendored reference data is complete and unchanged: every file matches the digest
recorded in tests/data/SHA256SUMS (taken from shared/reference-data when it was copied),
and, where ../shared is beside the clone, the shared copy too."""

import hashlib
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
    "riva-golden-car-synthetic",
)


@pytest.mark.parametrize("folder", FOLDERS)
def test_every_vendored_folder_carries_its_source_and_licence(folder):
    files = {p.name for p in (VENDORED_DATA / folder).iterdir()}
    assert "SOURCE.md" in files
    source = (VENDORED_DATA / folder / "SOURCE.md").read_text()
    licences = [f for f in files if f.startswith("LICENSE")]
    # without a licence file, SOURCE.md says why none applies
    assert licences or any(w in source for w in ("License:", "compiled by us")), folder


def _digests() -> dict[str, str]:
    lines = (VENDORED_DATA / "SHA256SUMS").read_text().splitlines()
    return {name: digest for digest, name in (line.split("  ", 1) for line in lines if line)}


@pytest.mark.parametrize("folder", FOLDERS)
def test_vendored_files_match_their_recorded_digests(folder):
    digests = _digests()
    files = sorted((VENDORED_DATA / folder).iterdir())
    assert files
    for vendored in files:
        name = f"{folder}/{vendored.name}"
        assert hashlib.sha256(vendored.read_bytes()).hexdigest() == digests[name], name
        shared = SHARED / folder / vendored.name
        if shared.exists():  # CI has ../shared beside the clone: the same bytes there
            assert vendored.read_bytes() == shared.read_bytes(), name
