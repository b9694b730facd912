import os
from pathlib import Path

import pytest
from hypothesis import settings

# The property-based fuzz tests draw the same examples on every run: whether a submission lands
# must not hang on a random draw. HISNET_FUZZ_RANDOM=1 explores new ones (HISNET_FUZZ_EXAMPLES
# sets how many for tests/input_errors/test_fuzz.py); what they find becomes a corpus case.
settings.register_profile("suite", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile("explore" if os.environ.get("HISNET_FUZZ_RANDOM") else "suite")

ROOT = Path(__file__).resolve().parents[1]
CIRCUITS = ROOT / "circuits"


@pytest.fixture(scope="session")
def halfcar_path() -> Path:
    return CIRCUITS / "halfcar.yaml"
