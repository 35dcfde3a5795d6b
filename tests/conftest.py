import clogcampaign  # noqa: F401  (sets NUMBA_CACHE_DIR keyed by the solver sources before numba loads)

from hypothesis import settings as _hyp_settings  # noqa: E402

# Property tests draw the same examples on every run (CI checks out clean, with no example
# database): a failure found once is found again, and a green run is not luck of the draw.
# HYPOTHESIS_PROFILE=explore draws new examples for local bug hunting.
_hyp_settings.register_profile("ci", derandomize=True)
_hyp_settings.register_profile("explore", derandomize=False)
_hyp_settings.load_profile(__import__("os").environ.get("HYPOTHESIS_PROFILE", "ci"))


import pytest  # noqa: E402


@pytest.fixture
def one_numba_thread():
    """Run the test on one Numba thread (the DEM and the reductions are then order-deterministic,
    so runs compare bit for bit); restores the previous count. Use with
    ``pytestmark = pytest.mark.usefixtures("one_numba_thread")``."""
    import numba
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(old)
