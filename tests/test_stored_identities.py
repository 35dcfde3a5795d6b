"""Every committed trial record under records/ must still be one of its campaign's planned trials:
a new scene key that enters the trial identity at its default would orphan them all (a fresh clone
would rerun hours of committed trials). Such keys belong in clogcampaign.expand.LATE_SCENE_KEYS."""
from pathlib import Path

import pytest

from clogcampaign.expand import trials
from clogcampaign.spec import load_campaign

RECORDS = Path(__file__).resolve().parents[1] / "records"
# stores with records (a store whose first trial is still running has none yet)
STORES = sorted(p for p in RECORDS.glob("*")
                if (p / "campaign.yaml").is_file() and any((p / "trials").glob("*.json")))


@pytest.mark.parametrize("store", STORES, ids=[p.name for p in STORES])
def test_committed_records_are_planned_trials_of_their_campaign(store):
    spec, _ = load_campaign(store / "campaign.yaml")
    planned = {t.trial_id for t in trials(spec)}
    stored = {p.stem for p in (store / "trials").glob("*.json")}
    assert stored <= planned, f"{store.name}: records no longer planned: {sorted(stored - planned)}"
